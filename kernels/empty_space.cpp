#include "empty_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fdvr {

void EmptySpaceMap::build_minmax(const Volume& v, float slack) {
  valid_ = false;
  bricks_ = {(v.dims.x + kBrickSize - 1) / kBrickSize, (v.dims.y + kBrickSize - 1) / kBrickSize,
             (v.dims.z + kBrickSize - 1) / kBrickSize};
  const size_t n = size_t(bricks_.x) * size_t(bricks_.y) * size_t(bricks_.z);
  lo_.assign(n, 0.f);
  hi_.assign(n, 0.f);
#pragma omp parallel for schedule(dynamic, 1)
  for (int bz = 0; bz < bricks_.z; ++bz)
    for (int by = 0; by < bricks_.y; ++by)
      for (int bx = 0; bx < bricks_.x; ++bx) {
        // The brick's voxels plus a one-voxel apron: trilinear samples inside the brick read those.
        int i0 = std::max(0, bx * kBrickSize - 1), i1 = std::min(v.dims.x - 1, (bx + 1) * kBrickSize);
        int j0 = std::max(0, by * kBrickSize - 1), j1 = std::min(v.dims.y - 1, (by + 1) * kBrickSize);
        int k0 = std::max(0, bz * kBrickSize - 1), k1 = std::min(v.dims.z - 1, (bz + 1) * kBrickSize);
        float lo = v.at(i0, j0, k0), hi = lo;
        for (int k = k0; k <= k1; ++k)
          for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
              float x = v.at(i, j, k);
              lo = std::min(lo, x);
              hi = std::max(hi, x);
            }
        size_t b = (size_t(bz) * size_t(bricks_.y) + size_t(by)) * size_t(bricks_.x) + size_t(bx);
        lo_[b] = lo - slack;
        hi_[b] = hi + slack;
      }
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
