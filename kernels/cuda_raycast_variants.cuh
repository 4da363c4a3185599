// The ray-cast variants of one sampling method FDVR_SAMPLING (a KernelSampling value) with counters
// (FDVR_COUNT = 1) or without: included by the translation units kernels/CMakeLists.txt generates, one per pair.
#include "cuda_raycast.cuh"
#include "variant_dispatch.h"

#define FDVR_LAUNCH_NAME_(K, C) launch_raycast_k##K##_c##C
#define FDVR_LAUNCH_NAME(K, C) FDVR_LAUNCH_NAME_(K, C)

namespace fdvr {

void FDVR_LAUNCH_NAME(FDVR_SAMPLING, FDVR_COUNT)(const KernelVariant& v, const RaycastLaunch& a) {
  constexpr KernelSampling K = KernelSampling(FDVR_SAMPLING);
  constexpr bool C = FDVR_COUNT != 0;
  if constexpr (K == KernelSampling::None) {
    if (v.shading) launch_one<K, false, false, true, C>(a);
    else launch_one<K, false, false, false, C>(a);
  } else {
    dispatch_blur_sources<K>(v, [&](auto, auto dof, auto tfbb, auto shade) {
      launch_one<K, decltype(dof)::value, decltype(tfbb)::value, decltype(shade)::value, C>(a);
    });
  }
}

}  // namespace fdvr
