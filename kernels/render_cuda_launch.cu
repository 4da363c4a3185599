// Picks the compiled ray-cast variant of a frame (the per-method launchers are in generated translation units, see
// cuda_raycast.cuh).
#include "cuda_raycast.cuh"

namespace fdvr {

namespace {
void launch(const KernelVariant& v, const RaycastLaunch& a, bool count) {
  switch (v.sampling) {
    case KernelSampling::None: return count ? launch_raycast_k0_c1(v, a) : launch_raycast_k0_c0(v, a);
    case KernelSampling::Stochastic: return count ? launch_raycast_k1_c1(v, a) : launch_raycast_k1_c0(v, a);
    case KernelSampling::Random: return count ? launch_raycast_k2_c1(v, a) : launch_raycast_k2_c0(v, a);
    case KernelSampling::StochasticNoReflection: return count ? launch_raycast_k3_c1(v, a) : launch_raycast_k3_c0(v, a);
    case KernelSampling::FullKernel: return count ? launch_raycast_k4_c1(v, a) : launch_raycast_k4_c0(v, a);
    case KernelSampling::StochasticCoherent: return count ? launch_raycast_k5_c1(v, a) : launch_raycast_k5_c0(v, a);
    case KernelSampling::Prefiltered: return count ? launch_raycast_k6_c1(v, a) : launch_raycast_k6_c0(v, a);
  }
}
}  // namespace

void launch_raycast(const KernelVariant& v, const RaycastLaunch& a) { launch(v, a, false); }
void launch_raycast_counting(const KernelVariant& v, const RaycastLaunch& a) { launch(v, a, true); }

}  // namespace fdvr
