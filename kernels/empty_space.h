// TF-aware empty-space skipping (issue "Measure it", part 3): the volume is cut into bricks with the min/max
// value of each (including the one-voxel apron trilinear filtering reads); a brick is empty for a TF when the
// TF has zero extinction over the brick's whole value range. Each brick stores its Chebyshev distance (in bricks)
// to the nearest visible brick. A step is skipped when no sample it could take is visible: without blur when its
// brick is empty; with DoF when the nearest visible brick is farther than the kernel's reach at the step's depth
// (a kernel point within r voxels lies at most ceil(r / brick) bricks away). TFBB needs no margin: a TFBB kernel
// is only drawn around a blurred material, whose brick is visible. Skipped samples would all have had opacity
// exactly 0, so deterministic images do not change.
#pragma once

#include <cstdint>
#include <vector>

#include "common.h"
#include "transfer_function.h"
#include "volume.h"

namespace fdvr {

constexpr int kBrickSize = 8;

struct SkipGridView {
  const uint8_t* distance = nullptr;  // per brick: bricks to the nearest visible one (0 = visible, capped at 255);
                                      // nullptr = skipping off
  Int3 bricks;
  // Index-space box around everything the TF makes visible (plus the blur reach when blurring): rays march only
  // through it. lo > hi when nothing is visible.
  Vec3 visible_lo, visible_hi;
};

// A lower bound on the bricks between the brick holding index position x and the nearest visible brick. Outside the
// grid (rays in the DoF margin) it is the larger of the clamped brick's distance and how far outside x lies: every
// visible brick is inside the grid, so in the Chebyshev metric neither can exceed the true distance.
FDVR_HD FDVR_INLINE int brick_distance(const SkipGridView& g, Vec3 x) {
  // Voxel centre i belongs to brick floor((i + 0.5) / kBrickSize) (the cell [i - 0.5, i + 0.5)).
  int b[3], out = 0;
  const int n[3] = {g.bricks.x, g.bricks.y, g.bricks.z};
  for (int a = 0; a < 3; ++a) {
    float f = floorf((x[a] + 0.5f) * (1.f / kBrickSize));
    f = clampf(f, -1.0e6f, 1.0e6f);
    int v = int(f);
    int c = v < 0 ? 0 : (v > n[a] - 1 ? n[a] - 1 : v);
    int o = v < c ? c - v : v - c;
    out = o > out ? o : out;
    b[a] = c;
  }
  int d = g.distance[(size_t(b[2]) * size_t(g.bricks.y) + size_t(b[1])) * size_t(g.bricks.x) + size_t(b[0])];
  return d > out ? d : out;
}

// Ray parameter where the ray leaves the brick that holds index position x (the brick's cell box), or with
// `grow` = k > 0 the block of (2k + 1)^3 bricks centred on it: every brick of that block lies within Chebyshev
// distance k of x's brick, which is what lets a ray jump k bricks further when the nearest visible brick is far.
FDVR_HD FDVR_INLINE float brick_exit(Vec3 x, Vec3 origin, Vec3 dir, float t_now, int grow = 0) {
  float t_exit = 3.0e38f;
  for (int a = 0; a < 3; ++a) {
    float d = dir[a];
    if (fabsf(d) < 1e-20f) continue;
    float b = floorf((x[a] + 0.5f) * (1.f / kBrickSize));
    float face = (d > 0.f ? (b + 1.f + float(grow)) : b - float(grow)) * float(kBrickSize) - 0.5f;
    float t = (face - origin[a]) / d;
    t_exit = minf(t_exit, t);
  }
  return maxf(t_exit, t_now);
}

class EmptySpaceMap {
 public:
  // Once per volume. `slack` widens every brick's value range (a GPU texture that stores the volume quantized can
  // return values up to one quantum outside the float voxels' range; the brick must still count as visible then).
  void build_minmax(const Volume& v, float slack = 0.f);
  // Visibility and brick distances for a TF. Returns the build time in milliseconds (the bench reports it: it
  // runs on every TF change).
  double build_occupancy(const TransferTable& t);
  // Rebuilds after a TF change (invalidate()); true when it rebuilt.
  bool update(const TransferTable& t) {
    if (valid_) return false;
    last_build_ms_ = build_occupancy(t);
    valid_ = true;
    return true;
  }
  void invalidate() { valid_ = false; }
  double last_build_ms() const { return last_build_ms_; }
  const std::vector<uint8_t>& distances() const { return distance_; }
  Int3 bricks() const { return bricks_; }
  // Each brick's value range (apron included, slack applied), brick x fastest: what build_minmax found.
  const std::vector<float>& brick_min() const { return lo_; }
  const std::vector<float>& brick_max() const { return hi_; }
  double occupied_fraction() const;
  // The visible box (brick-aligned, index space, cell-centred bounds) of the undilated occupancy.
  Vec3 visible_lo() const { return visible_lo_; }
  Vec3 visible_hi() const { return visible_hi_; }
  SkipGridView view(float reach) const {
    Vec3 r{reach, reach, reach};
    return {distance_.data(), bricks_, visible_lo_ - r, visible_hi_ + r};
  }

 private:
  Int3 bricks_;
  std::vector<float> lo_, hi_;
  std::vector<uint8_t> distance_;
  bool valid_ = false;
  Vec3 visible_lo_, visible_hi_;
  double last_build_ms_ = 0.0;
};

}  // namespace fdvr
