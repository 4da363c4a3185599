// The counting ray-cast variants (see cuda_raycast.cuh): the same code with per-step counters, so every GPU
// samples/s the bench reports divides the steps this very kernel takes.
#include "cuda_raycast.cuh"
#include "variant_dispatch.h"

namespace fdvr {

void launch_raycast_counting(const KernelVariant& v, const RaycastLaunch& a) {
  launch_raycast_variant<true>(v, a, [](const KernelVariant& kv, auto&& f) { dispatch_variant(kv, f); });
}

}  // namespace fdvr
