// Trilinear reconstruction on the host, clamped to the edge voxels: the CPU twin of a CUDA 3D texture with
// linear filtering and clamp addressing (voxel centres at integer index positions).
#pragma once

#include <cstddef>

#include "common.h"
#include "prefilter.h"

namespace fdvr {

struct CpuSampler {
  const float* data = nullptr;
  int nx = 0, ny = 0, nz = 0;

  FDVR_INLINE float sample(Vec3 p) const {
    float x = clampf(p.x, 0.f, float(nx - 1)), y = clampf(p.y, 0.f, float(ny - 1)),
          z = clampf(p.z, 0.f, float(nz - 1));
    int i0 = int(x), j0 = int(y), k0 = int(z);
    int i1 = i0 + 1 < nx ? i0 + 1 : i0, j1 = j0 + 1 < ny ? j0 + 1 : j0, k1 = k0 + 1 < nz ? k0 + 1 : k0;
    float fx = x - float(i0), fy = y - float(j0), fz = z - float(k0);
    const size_t sx = size_t(nx), sxy = size_t(nx) * size_t(ny);
    // One base address and the three neighbour offsets (0 at the clamped far edge).
    const float* b = data + size_t(k0) * sxy + size_t(j0) * sx + size_t(i0);
    const size_t di = size_t(i1 - i0), dj = size_t(j1 - j0) * sx, dk = size_t(k1 - k0) * sxy;
    float c00 = lerpf(b[0], b[di], fx), c10 = lerpf(b[dj], b[dj + di], fx);
    float c01 = lerpf(b[dk], b[dk + di], fx), c11 = lerpf(b[dk + dj], b[dk + dj + di], fx);
    return lerpf(lerpf(c00, c10, fy), lerpf(c01, c11, fy), fz);
  }
};

// What the CPU backend's ray caster reads: the voxels, and the classified pyramid of the prefiltered estimator
// (prefilter.h), which the CUDA backend reads from a mipmapped texture.
struct CpuRayCastSampler : CpuSampler {
  PrefilterView prefilter;

  int prefilter_levels() const { return prefilter.levels; }
  float prefilter_support() const { return prefilter.support; }
  Vec4 sample_prefiltered(Vec3 p, float level) const { return prefilter_sample(prefilter, p, level); }
};

}  // namespace fdvr
