#include "empty_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace fdvr {

void EmptySpaceMap::build_minmax(const Volume& v) {
  valid_ = false;
  bricks_ = {(v.dims.x + kBrickSize - 1) / kBrickSize, (v.dims.y + kBrickSize - 1) / kBrickSize,
             (v.dims.z + kBrickSize - 1) / kBrickSize};
  const size_t n = size_t(bricks_.x) * size_t(bricks_.y) * size_t(bricks_.z);
  lo_.assign(n, 0.f);
  hi_.assign(n, 0.f);
  dilation_ = -1.f;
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
        lo_[b] = lo;
        hi_[b] = hi;
      }
}

double EmptySpaceMap::build_occupancy(const TransferTable& t, float dilate_voxels) {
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
  dilation_ = dilate_voxels;
  const int r = dilate_voxels > 0.f ? int(std::ceil(dilate_voxels / float(kBrickSize))) : 0;
  if (r == 0) {
    occupied_ = std::move(visible);
  } else {
    // Separable max filter over bricks (a box of +-r bricks): conservative for any kernel shape within reach.
    occupied_ = visible;
    std::vector<uint8_t> tmp(n);
    auto idx = [&](int x, int y, int z) { return (size_t(z) * size_t(bricks_.y) + size_t(y)) * size_t(bricks_.x) + size_t(x); };
    for (int axis = 0; axis < 3; ++axis) {
      tmp = occupied_;
      const int len = axis == 0 ? bricks_.x : (axis == 1 ? bricks_.y : bricks_.z);
      for (int z = 0; z < bricks_.z; ++z)
        for (int y = 0; y < bricks_.y; ++y)
          for (int x = 0; x < bricks_.x; ++x) {
            int pos = axis == 0 ? x : (axis == 1 ? y : z);
            uint8_t any = 0;
            for (int d = std::max(0, pos - r); d <= std::min(len - 1, pos + r) && !any; ++d)
              any = axis == 0 ? tmp[idx(d, y, z)] : (axis == 1 ? tmp[idx(x, d, z)] : tmp[idx(x, y, d)]);
            occupied_[idx(x, y, z)] = any;
          }
    }
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double EmptySpaceMap::occupied_fraction() const {
  if (occupied_.empty()) return 1.0;
  size_t k = 0;
  for (uint8_t o : occupied_) k += o;
  return double(k) / double(occupied_.size());
}

}  // namespace fdvr
