// The timed ray-cast variants (see cuda_raycast.cuh).
#include "cuda_raycast.cuh"
#include "variant_dispatch.h"

namespace fdvr {

void launch_raycast(const KernelVariant& v, const RaycastLaunch& a) {
  launch_raycast_variant<false>(v, a, [](const KernelVariant& kv, auto&& f) { dispatch_variant(kv, f); });
}

}  // namespace fdvr
