#include "renderer.h"

namespace fdvr {

std::string KernelVariant::name() const {
  static const char* names[] = {"full-focus", "stochastic", "random", "stochastic-no-reflection", "full-kernel",
                                "stochastic-coherent", "prefiltered"};
  std::string s = names[int(sampling)];
  if (sampling != KernelSampling::None) s += dof && tfbb ? "+dof+tfbb" : (dof ? "+dof" : "+tfbb");
  if (shading) s += "+shading";
  return s;
}

float skip_reach_index(const KernelVariant& v, const RenderParams& p) {
  if (v.sampling == KernelSampling::None) return 0.f;
  if (v.sampling == KernelSampling::Prefiltered) return 5.f * p.blur_reach_index + 8.f;
  return p.blur_reach_index;
}

KernelVariant select_variant(const RenderParams& p) {
  KernelVariant v;
  v.shading = p.shading;
  // Phi = 0 is exactly full focus: no DoF work at all; nor when the whole volume lies in the in-focus band.
  v.dof = p.dof && p.lens.aperture_mm > 0.f && p.dof_max_blur > 1;
  v.tfbb = p.tfbb && p.tfbb_max_blur > 1;  // every material sharp: TFBB changes nothing, so run without it
  if (v.dof || v.tfbb) v.sampling = p.sampling == KernelSampling::None ? KernelSampling::Stochastic : p.sampling;
  return v;
}

}  // namespace fdvr
