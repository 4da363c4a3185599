// TF-aware empty-space skipping (issue "Measure it", part 3): the volume is cut into bricks with the min/max
// value of each (including the one-voxel apron trilinear filtering reads); a brick is empty for a TF when the
// TF has zero extinction over the brick's whole value range. Rays jump over empty bricks: every sample skipped
// would have had opacity exactly 0, so the image does not change. For blurred rendering the occupancy is
// dilated by the largest kernel reach, so kernel points that could land in visible bricks are never skipped.
#pragma once

#include <cstdint>
#include <vector>

#include "common.h"
#include "transfer_function.h"
#include "volume.h"

namespace fdvr {

constexpr int kBrickSize = 8;

struct SkipGridView {
  const uint8_t* occupied = nullptr;  // 1 = may hold visible samples; nullptr = skipping off
  Int3 bricks;
  // Index-space box around everything the TF makes visible (plus the blur reach when blurring): rays march only
  // through it. lo > hi when nothing is visible.
  Vec3 visible_lo, visible_hi;
};

FDVR_HD FDVR_INLINE bool brick_occupied(const SkipGridView& g, Vec3 x) {
  // Voxel centre i belongs to brick floor((i + 0.5) / kBrickSize) (the cell [i - 0.5, i + 0.5)).
  int bx = int(floorf((x.x + 0.5f) * (1.f / kBrickSize))), by = int(floorf((x.y + 0.5f) * (1.f / kBrickSize))),
      bz = int(floorf((x.z + 0.5f) * (1.f / kBrickSize)));
  if (bx < 0 || by < 0 || bz < 0 || bx >= g.bricks.x || by >= g.bricks.y || bz >= g.bricks.z) return true;
  return g.occupied[(size_t(bz) * size_t(g.bricks.y) + size_t(by)) * size_t(g.bricks.x) + size_t(bx)] != 0;
}

// Ray parameter where the ray leaves the brick that holds index position x (the brick's cell box).
FDVR_HD FDVR_INLINE float brick_exit(Vec3 x, Vec3 origin, Vec3 dir, float t_now) {
  float t_exit = 3.0e38f;
  for (int a = 0; a < 3; ++a) {
    float d = dir[a];
    if (fabsf(d) < 1e-20f) continue;
    float b = floorf((x[a] + 0.5f) * (1.f / kBrickSize));
    float face = (d > 0.f ? (b + 1.f) : b) * float(kBrickSize) - 0.5f;
    float t = (face - origin[a]) / d;
    t_exit = minf(t_exit, t);
  }
  return maxf(t_exit, t_now);
}

class EmptySpaceMap {
 public:
  void build_minmax(const Volume& v);      // once per volume
  // Occupancy for a TF, dilated by `dilate_voxels` (the blur reach in voxel index units). Returns the build
  // time in milliseconds (the bench reports it: it runs on every TF change).
  double build_occupancy(const TransferTable& t, float dilate_voxels);
  // Rebuilds the occupancy if the TF changed (invalidate()) or the dilation differs; true when it rebuilt.
  bool update(const TransferTable& t, float dilate_voxels) {
    if (valid_ && dilate_voxels == dilation_) return false;
    last_build_ms_ = build_occupancy(t, dilate_voxels);
    valid_ = true;
    return true;
  }
  void invalidate() { valid_ = false; }
  double last_build_ms() const { return last_build_ms_; }
  const std::vector<uint8_t>& occupancy() const { return occupied_; }
  Int3 bricks() const { return bricks_; }
  float dilation() const { return dilation_; }
  double occupied_fraction() const;
  // The visible box (brick-aligned, index space, cell-centred bounds) of the undilated occupancy.
  Vec3 visible_lo() const { return visible_lo_; }
  Vec3 visible_hi() const { return visible_hi_; }
  SkipGridView view(float reach) const {
    Vec3 r{reach, reach, reach};
    return {occupied_.data(), bricks_, visible_lo_ - r, visible_hi_ + r};
  }

 private:
  Int3 bricks_;
  std::vector<float> lo_, hi_;
  std::vector<uint8_t> occupied_;
  float dilation_ = -1.f;
  bool valid_ = false;
  Vec3 visible_lo_, visible_hi_;
  double last_build_ms_ = 0.0;
};

}  // namespace fdvr
