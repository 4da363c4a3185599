#include "empty_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

namespace fdvr {

void EmptySpaceMap::build_minmax(const Volume& v, float slack) {
  valid_ = false;
  bricks_ = {(v.dims.x + kBrickSize - 1) / kBrickSize, (v.dims.y + kBrickSize - 1) / kBrickSize,
             (v.dims.z + kBrickSize - 1) / kBrickSize};
  const size_t n = size_t(bricks_.x) * size_t(bricks_.y) * size_t(bricks_.z);
  lo_.assign(n, std::numeric_limits<float>::max());
  hi_.assign(n, std::numeric_limits<float>::lowest());
  // Brick (bx, by, bz) covers its voxels plus a one-voxel apron (trilinear samples inside the brick read those):
  // i in [bx * B - 1, (bx + 1) * B], clamped to the volume, and the same along j and k. The volume is read row by
  // row, in memory order, and each row's range per brick column is folded into every brick whose (apron-widened)
  // j and k ranges hold that row: a brick-by-brick walk jumped a plane ahead every 10 values and took 0.55 s for a
  // 512x512x500 volume on two cores. One z-slab of bricks per task, so no two tasks write the same brick.
  const int nx = v.dims.x, ny = v.dims.y, nz = v.dims.z, bxn = bricks_.x, byn = bricks_.y;
#pragma omp parallel
  {
    std::vector<float> row_lo(static_cast<size_t>(bxn)), row_hi(static_cast<size_t>(bxn));
#pragma omp for schedule(dynamic, 1)
    for (int bz = 0; bz < bricks_.z; ++bz) {
      const int k0 = std::max(0, bz * kBrickSize - 1), k1 = std::min(nz - 1, (bz + 1) * kBrickSize);
      float* slab_lo = lo_.data() + size_t(bz) * size_t(byn) * size_t(bxn);
      float* slab_hi = hi_.data() + size_t(bz) * size_t(byn) * size_t(bxn);
      for (int k = k0; k <= k1; ++k)
        for (int j = 0; j < ny; ++j) {
          const float* row = v.voxels.data() + v.index(0, j, k);
          for (int bx = 0; bx < bxn; ++bx) {
            const int i0 = std::max(0, bx * kBrickSize - 1), i1 = std::min(nx - 1, (bx + 1) * kBrickSize);
            float lo = row[i0], hi = row[i0];
            for (int i = i0 + 1; i <= i1; ++i) lo = std::min(lo, row[i]), hi = std::max(hi, row[i]);
            row_lo[size_t(bx)] = lo;
            row_hi[size_t(bx)] = hi;
          }
          // Row j lies in brick j / B, in the brick below when it is that brick's upper apron (j % B == 0), and in
          // the brick above when it is that brick's lower apron (j % B == B - 1).
          const int home = j / kBrickSize;
          for (int by = std::max(0, home - (j % kBrickSize == 0 ? 1 : 0));
               by <= std::min(byn - 1, home + (j % kBrickSize == kBrickSize - 1 ? 1 : 0)); ++by) {
            float* blo = slab_lo + size_t(by) * size_t(bxn);
            float* bhi = slab_hi + size_t(by) * size_t(bxn);
            for (int bx = 0; bx < bxn; ++bx) {
              blo[bx] = std::min(blo[bx], row_lo[size_t(bx)]);
              bhi[bx] = std::max(bhi[bx], row_hi[size_t(bx)]);
            }
          }
        }
    }
  }
  for (size_t b = 0; b < n; ++b) lo_[b] -= slack, hi_[b] += slack;
}

double EmptySpaceMap::build_occupancy(const TransferTable& t) {
  auto start = std::chrono::steady_clock::now();
  // prefix[i] = number of table entries 0..i-1 with non-zero extinction: "any visible entry in [a, b]" is O(1).
  const int size = int(t.rgb_sigma.size());
  std::vector<int> prefix(size_t(size) + 1, 0);
  for (int i = 0; i < size; ++i) prefix[size_t(i) + 1] = prefix[size_t(i)] + (t.rgb_sigma[size_t(i)].w > 0.f ? 1 : 0);
  const float scale = float(size - 1) / (t.v1 - t.v0);
  const size_t n = lo_.size();
  std::vector<uint8_t> visible(n, 0);
  for (size_t b = 0; b < n; ++b) {
    // The table entries a lookup of any value in [lo, hi] may touch (linear interpolation reads two).
    int a = int(std::floor(std::clamp((lo_[b] - t.v0) * scale, 0.f, float(size - 1))));
    int c = std::min(size - 1, int(std::floor(std::clamp((hi_[b] - t.v0) * scale, 0.f, float(size - 1)))) + 1);
    visible[b] = prefix[size_t(c) + 1] - prefix[size_t(a)] > 0;
  }
  Int3 bmin{bricks_.x, bricks_.y, bricks_.z}, bmax{-1, -1, -1};
  for (int z = 0; z < bricks_.z; ++z)
    for (int y = 0; y < bricks_.y; ++y)
      for (int x = 0; x < bricks_.x; ++x)
        if (visible[(size_t(z) * size_t(bricks_.y) + size_t(y)) * size_t(bricks_.x) + size_t(x)]) {
          bmin = {std::min(bmin.x, x), std::min(bmin.y, y), std::min(bmin.z, z)};
          bmax = {std::max(bmax.x, x), std::max(bmax.y, y), std::max(bmax.z, z)};
        }
  if (bmax.x < 0) {
    visible_lo_ = {1.f, 1.f, 1.f};  // nothing visible: an empty box
    visible_hi_ = {0.f, 0.f, 0.f};
  } else {
    visible_lo_ = {float(bmin.x * kBrickSize) - 0.5f, float(bmin.y * kBrickSize) - 0.5f, float(bmin.z * kBrickSize) - 0.5f};
    visible_hi_ = {float((bmax.x + 1) * kBrickSize) - 0.5f, float((bmax.y + 1) * kBrickSize) - 0.5f,
                   float((bmax.z + 1) * kBrickSize) - 0.5f};
  }
  // Chebyshev distance transform on the brick grid: two raster passes over the 13 causal neighbours each way
  // give the exact L-infinity distance to the nearest visible brick.
  distance_.assign(n, 255);
  auto idx = [&](int x, int y, int z) { return (size_t(z) * size_t(bricks_.y) + size_t(y)) * size_t(bricks_.x) + size_t(x); };
  for (size_t b = 0; b < n; ++b)
    if (visible[b]) distance_[b] = 0;
  auto relax = [&](int x, int y, int z, int sign) {
    uint8_t best = distance_[idx(x, y, z)];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          // causal neighbours: those already visited in this pass's scan order
          int order = dz * 9 + dy * 3 + dx;
          if (order * sign >= 0) continue;
          int nx = x + dx, ny = y + dy, nz = z + dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= bricks_.x || ny >= bricks_.y || nz >= bricks_.z) continue;
          int d = distance_[idx(nx, ny, nz)] + 1;
          if (d < best) best = uint8_t(d);
        }
    distance_[idx(x, y, z)] = best;
  };
  for (int z = 0; z < bricks_.z; ++z)
    for (int y = 0; y < bricks_.y; ++y)
      for (int x = 0; x < bricks_.x; ++x) relax(x, y, z, +1);
  for (int z = bricks_.z - 1; z >= 0; --z)
    for (int y = bricks_.y - 1; y >= 0; --y)
      for (int x = bricks_.x - 1; x >= 0; --x) relax(x, y, z, -1);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double EmptySpaceMap::occupied_fraction() const {
  if (distance_.empty()) return 1.0;
  size_t k = 0;
  for (uint8_t d : distance_) k += d == 0;
  return double(k) / double(distance_.size());
}

}  // namespace fdvr
