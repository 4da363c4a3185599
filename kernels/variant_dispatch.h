// Maps a runtime KernelVariant onto the compiled template variants. `f` is a generic callable taking
// (integral_constant<KernelSampling>, bool_constant dof, bool_constant tfbb, bool_constant shading).
// 38 variants: full focus with/without shading, and 6 sampling methods x {DoF, TFBB, DoF+TFBB} x shading.
#pragma once

#include <type_traits>

#include "renderer.h"

namespace fdvr {

template <KernelSampling K, class F>
void dispatch_blur_sources(const KernelVariant& v, F&& f) {
  using KC = std::integral_constant<KernelSampling, K>;
  auto with_shading = [&](auto dof, auto tfbb) {
    if (v.shading) f(KC{}, dof, tfbb, std::true_type{});
    else f(KC{}, dof, tfbb, std::false_type{});
  };
  if (v.dof && v.tfbb) with_shading(std::true_type{}, std::true_type{});
  else if (v.dof) with_shading(std::true_type{}, std::false_type{});
  else with_shading(std::false_type{}, std::true_type{});
}

template <class F>
void dispatch_variant(const KernelVariant& v, F&& f) {
  switch (v.sampling) {
    case KernelSampling::None:
      using KN = std::integral_constant<KernelSampling, KernelSampling::None>;
      if (v.shading) f(KN{}, std::false_type{}, std::false_type{}, std::true_type{});
      else f(KN{}, std::false_type{}, std::false_type{}, std::false_type{});
      return;
    case KernelSampling::Stochastic:
      return dispatch_blur_sources<KernelSampling::Stochastic>(v, f);
    case KernelSampling::Random:
      return dispatch_blur_sources<KernelSampling::Random>(v, f);
    case KernelSampling::StochasticNoReflection:
      return dispatch_blur_sources<KernelSampling::StochasticNoReflection>(v, f);
    case KernelSampling::FullKernel:
      return dispatch_blur_sources<KernelSampling::FullKernel>(v, f);
    case KernelSampling::StochasticCoherent:
      return dispatch_blur_sources<KernelSampling::StochasticCoherent>(v, f);
    case KernelSampling::Prefiltered:
      return dispatch_blur_sources<KernelSampling::Prefiltered>(v, f);
  }
}

}  // namespace fdvr
