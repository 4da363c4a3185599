// The CUDA ray-cast kernel and its launcher, shared by the translation units that instantiate it: the timed
// variants (render_cuda_launch.cu) and the counting variants (render_cuda_count.cu), compiled in parallel.
#pragma once

#include <cuda_runtime.h>

#include "raycast.h"
#include "renderer.h"

namespace fdvr {

// The volume as a 16-bit texture (half the bytes of float voxels: more of it in the texture cache, which is what
// scattered kernel points miss), read as normalized floats and mapped back to the volume's units: v0 + range * f.
struct CudaSampler {
  cudaTextureObject_t tex = 0;
  float scale = 1.f;  // 1 / downsampling factor when the volume did not fit (see downsample())
  float v0 = 0.f, range = 1.f;
  FDVR_HD float sample(Vec3 p) const {
#ifdef __CUDA_ARCH__
    return fmaf(range, tex3D<float>(tex, (p.x + 0.5f) * scale, (p.y + 0.5f) * scale, (p.z + 0.5f) * scale), v0);
#else
    (void)p;
    return 0.f;  // never called on the host: the host uses CpuSampler
#endif
  }
};

// Everything one ray-cast launch reads.
struct RaycastLaunch {
  RenderParams p;
  CudaSampler vol;
  TransferTableView tf;
  SamplingTables tabs;
  SkipGridView skip;
  float4* frame = nullptr;
  float4* sum = nullptr;
  int accumulate = 0;
  unsigned long long* counters = nullptr;  // steps, volume fetches, kernel fetches (counting variants only)
  int perm_entries = 0;                    // S entries the frame can index (largest n squared)
  dim3 grid, block;
  cudaStream_t stream = nullptr;
};

// The timed variant: no counters.
void launch_raycast(const KernelVariant& v, const RaycastLaunch& a);
// The same variant with per-step counters (RenderStats on the GPU): an extra, untimed launch that writes no image.
void launch_raycast_counting(const KernelVariant& v, const RaycastLaunch& a);

constexpr int kBlockX = 16, kBlockY = 8;

template <KernelSampling K, bool Dof, bool Tfbb, bool Shade, bool CountStats>
__global__ void __launch_bounds__(kBlockX * kBlockY)
    raycast_kernel(RenderParams p, CudaSampler vol, TransferTableView tf, SamplingTables tabs, SkipGridView skip,
                   float4* frame, float4* sum, int accumulate, unsigned long long* counters, int perm_entries) {
  // The permutation seed S is read twice, dependently, at every blurred step: from shared memory those two loads
  // cost a few cycles each instead of an L1 round trip.
  if constexpr (K != KernelSampling::None) {
    extern __shared__ uint16_t s_perm[];
    const int tid = threadIdx.y * blockDim.x + threadIdx.x, nt = blockDim.x * blockDim.y;
    for (int i = tid; i < perm_entries; i += nt) s_perm[i] = tabs.S[i];
    __syncthreads();
    tabs.S = s_perm;
  }
  int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= p.camera.width || y >= p.camera.height) return;
  RayCounters cnt;
  Vec4 c = cast_ray<CudaSampler, K, Dof, Tfbb, Shade, CountStats>(p, vol, tf, tabs, skip, x, y, cnt);
  if constexpr (CountStats) {
    if (cnt.steps) atomicAdd(&counters[0], (unsigned long long)cnt.steps);
    if (cnt.fetches) atomicAdd(&counters[1], (unsigned long long)cnt.fetches);
    if (cnt.kernel_fetches) atomicAdd(&counters[2], (unsigned long long)cnt.kernel_fetches);
    return;
  }
  size_t i = size_t(y) * size_t(p.camera.width) + size_t(x);
  float4 v = make_float4(c.x, c.y, c.z, c.w);
  frame[i] = v;
  if (accumulate) {
    float4 s = sum[i];
    sum[i] = make_float4(s.x + v.x, s.y + v.y, s.z + v.z, s.w + v.w);
  } else {
    sum[i] = v;
  }
}

template <bool CountStats, class Dispatch>
void launch_raycast_variant(const KernelVariant& v, const RaycastLaunch& a, Dispatch&& dispatch) {
  dispatch(v, [&](auto k, auto dof, auto tfbb, auto shade) {
    constexpr KernelSampling K = decltype(k)::value;
    const size_t shmem = K != KernelSampling::None ? size_t(a.perm_entries) * sizeof(uint16_t) : 0;
    raycast_kernel<K, decltype(dof)::value, decltype(tfbb)::value, decltype(shade)::value, CountStats>
        <<<a.grid, a.block, shmem, a.stream>>>(a.p, a.vol, a.tf, a.tabs, a.skip, a.frame, a.sum, a.accumulate,
                                               a.counters, a.perm_entries);
  });
}

}  // namespace fdvr
