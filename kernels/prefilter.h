// The prefiltered estimator ("prefiltered", a bench method of its own; issue "Rules for new estimators"): one fetch
// from a mip pyramid of the classified volume stands for the n x n kernel's average at a blurred step.
//
// What the full kernel computes at a step of size n is the mean of the classified colour and opacity over n^2
// points on a square of side n pixels (at the step's depth) in the plane parallel to the image. The pyramid stores
// the classified volume (colour relative to the empty-space colour, opacity of one nominal step) box-averaged
// 2x, 4x, ... per axis, so one trilinear, mip-interpolated fetch at the right level is a mean of the same
// classified values over a region of about the kernel's size: post-classification averaging, as the kernel does.
// The fetch's level matches the kernel's spread, not its width: the n points spaced s voxels apart have variance
// s^2 (n^2 - 1) / 12 per lateral axis, and a level-l texel (a box of 2^l voxels) read trilinearly has
// (2^l)^2 / 4, so 2^l = s sqrt((n^2 - 1) / 3) (n = 30: 17.3 s, not 30 s).
//
// What it changes in the image's statistics, against the full kernel (app/bench/README.md, "New estimators"):
// - it has no variance: one deterministic value per step, no noise, no convergence over frames, and a bias instead;
// - the box is isotropic in voxels: it also averages along the ray (the kernel does not) over 2^l voxels, which
//   smears opacity in depth, and it is axis-aligned, not the kernel's square in the image plane;
// - its levels are powers of two, interpolated, so the footprint matches the kernel's spread only on average; the
//   largest level caps the blur (volumes under 8 voxels on a side get no pyramid and render as full focus);
// - below 2 voxels of footprint it blends the sharp centre sample with level 1;
// - clipped first and last segments take the mean opacity through the segment-length law (the kernel takes the law
//   per point and then the mean);
// - shading lights the blurred colour with the centre's gradient (the kernel lights every point);
// - crop box and clip planes are baked into the pyramid per voxel centre, so a changed crop rebuilds it;
// - with DoF alone, one read stands for up to 16 steps of the grid where the footprint is wide (PrefilterStride).
// Empty-space skipping stays exact: a region whose bricks are all TF-empty holds exactly zero in the pyramid, and
// the skip reach covers the fetch's whole support (prefilter_reach_voxels), so skipping on renders the image of
// skipping off bit for bit.
#pragma once

#include "common.h"
#include "lens.h"

namespace fdvr {

// Levels kept: level 1 (half resolution) up to kMaxPrefilterLevels, while every axis has at least 4 texels (below
// that a level's texels get much wider than 2^l voxels and the support bound below would not hold).
constexpr int kMaxPrefilterLevels = 10;

// The pyramid as the CPU backend reads it (the CUDA backend reads the same levels from a mipmapped texture).
// Level m (0-based) is the volume box-averaged 2^(m+1) times; every level spans the whole volume box, and its dims
// halve, rounded down, from level to level, as CUDA's mipmapped arrays do. Outside the box a fetch reads zero
// (border addressing): empty space.
struct PrefilterView {
  const Vec4* level[kMaxPrefilterLevels] = {};
  Int3 dims[kMaxPrefilterLevels];
  int levels = 0;       // 0: no pyramid (volume too small), blurred steps fall back to the centre sample
  Vec3 inv_volume_dims;  // 1 / the full-resolution dims: index position -> normalized [0, 1] coordinate
  // How far a read of level m reaches, in units of 2^m voxels: the largest distance, over levels and axes, from a
  // point to a voxel centre that a trilinear read of that level there can include (one texel to the texels read,
  // then the farthest voxel a texel averages). 3 when every level halves exactly; at most 16/3 otherwise.
  float support = 6.f;
};

// The footprint in voxels that stands for an n x n kernel whose points are s voxels apart: variance-matched (see
// the top of this file), at least one voxel.
FDVR_HD FDVR_INLINE float prefilter_footprint(int n, float s) {
  const float f = s * sqrtf(float(n * n - 1) * (1.f / 3.f));
  return f > 1.f ? f : 1.f;
}

// How far from the sample point a read for this footprint can see a voxel, in voxels per axis, for a pyramid of
// the given support (PrefilterView::support): a footprint in [2^k, 2^(k+1)) reads levels k and k + 1 of the
// pyramid (0-based k - 1 and k), whose reach is at most support * 2^k <= support * footprint.
FDVR_HD FDVR_INLINE float prefilter_reach_voxels(float footprint, float support) { return support * footprint + 0.5f; }

// A texel of one level, zero outside the level.
FDVR_HD FDVR_INLINE Vec4 prefilter_texel(const Vec4* t, Int3 d, int i, int j, int k) {
  if (i < 0 || j < 0 || k < 0 || i >= d.x || j >= d.y || k >= d.z) return {};
  return t[(size_t(k) * size_t(d.y) + size_t(j)) * size_t(d.x) + size_t(i)];
}

FDVR_HD FDVR_INLINE Vec4 lerp4(Vec4 a, Vec4 b, float w) {
  return {lerpf(a.x, b.x, w), lerpf(a.y, b.y, w), lerpf(a.z, b.z, w), lerpf(a.w, b.w, w)};
}

// Trilinear read of one level at normalized coordinates u (border zero), as the texture unit does it.
FDVR_HD FDVR_INLINE Vec4 prefilter_trilinear(const Vec4* t, Int3 d, Vec3 u) {
  const float x = u.x * float(d.x) - 0.5f, y = u.y * float(d.y) - 0.5f, z = u.z * float(d.z) - 0.5f;
  const float fx0 = floorf(x), fy0 = floorf(y), fz0 = floorf(z);
  const int i = int(fx0), j = int(fy0), k = int(fz0);
  const float fx = x - fx0, fy = y - fy0, fz = z - fz0;
  if (i >= 0 && j >= 0 && k >= 0 && i + 1 < d.x && j + 1 < d.y && k + 1 < d.z) {
    // All eight texels inside (nearly every read): no border tests.
    const size_t sx = size_t(d.x), sxy = size_t(d.x) * size_t(d.y);
    const Vec4* b = t + size_t(k) * sxy + size_t(j) * sx + size_t(i);
    const Vec4 c00 = lerp4(b[0], b[1], fx), c10 = lerp4(b[sx], b[sx + 1], fx);
    const Vec4 c01 = lerp4(b[sxy], b[sxy + 1], fx), c11 = lerp4(b[sxy + sx], b[sxy + sx + 1], fx);
    return lerp4(lerp4(c00, c10, fy), lerp4(c01, c11, fy), fz);
  }
  Vec4 r{};
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const float w = (di ? fx : 1.f - fx) * (dj ? fy : 1.f - fy) * (dk ? fz : 1.f - fz);
    const Vec4 v = prefilter_texel(t, d, i + di, j + dj, k + dk);
    r.x += w * v.x;
    r.y += w * v.y;
    r.z += w * v.z;
    r.w += w * v.w;
  }
  return r;
}

// The mip-interpolated read at fractional level m (0 = level 1 of the pyramid), clamped to the levels there are.
FDVR_HD FDVR_INLINE Vec4 prefilter_sample(const PrefilterView& pf, Vec3 index_pos, float m) {
  const Vec3 u{(index_pos.x + 0.5f) * pf.inv_volume_dims.x, (index_pos.y + 0.5f) * pf.inv_volume_dims.y,
               (index_pos.z + 0.5f) * pf.inv_volume_dims.z};
  m = clampf(m, 0.f, float(pf.levels - 1));
  const int a = clampi(int(m), 0, pf.levels - 2 > 0 ? pf.levels - 2 : 0);  // the finer of the two levels read
  const float w = m - float(a);
  const Vec4 v0 = prefilter_trilinear(pf.level[a], pf.dims[a], u);
  if (!(w > 0.f)) return v0;  // also every read of a one-level pyramid (m is clamped to 0)
  return lerp4(v0, prefilter_trilinear(pf.level[a + 1], pf.dims[a + 1], u), w);
}

// Larger steps through blurred stretches (DoF only): one read of the pyramid stands for up to 2^L consecutive
// segments of the ray's step grid, where the footprint is wide enough that the box-filtered field hardly changes
// over the stride. The strides are dyadic blocks of the grid's global index, so the step grid stays the one full
// focus uses: a stride ends on grid boundaries, in-focus steps are untouched, and the segment lengths still
// telescope. A block of 2^L segments is one stride when it "fits" and its parent block does not. Fitting is
// monotone (a block that fits has halves that fit), so the strides are a partition of the grid that depends on the
// ray alone, never on where a march entered it: a march that resumes after an empty-space jump at the start of the
// stride that holds its landing point takes the very steps of a march that never jumped, and skipping stays exact.
//
// What it changes in the image's statistics: a stride composites the mean opacity a of its midpoint's read over its
// whole length, 1 - (1 - a)^m for m segments, where one read per segment composites the product of m reads that
// differ only by the change of the box-filtered field over at most 1 / kPrefilterStridesPerFootprint of the
// footprint along the ray.
constexpr float kPrefilterStridesPerFootprint = 2.f;  // a stride spans at most half the footprint
constexpr int kPrefilterMaxStrideLog2 = 4;            // at most 16 segments a read

struct PrefilterStride {
  DepthBlur blur;            // the ray's blur by depth
  float sharpest = 0;        // the depth of least blur on the ray, focus / k (k <= 0: none, the level falls all along)
  float depth_per_index = 0; // camera depth per unit of grid index: step * cos_theta
  float depth_shift = 0;     // the grid's boundary b(g) lies at depth (g + shift) * depth_per_index
  float kernel_voxels = 0;   // kernel point spacing in voxels at unit depth (prefilter_footprint's s per depth)
  float step_voxels = 1;     // one grid segment's length in voxels
  int max_log2 = 0;          // strides of at most 2^max_log2 segments

  // max_stride: RenderParams::prefilter_max_stride, capped at 2^kPrefilterMaxStrideLog2.
  FDVR_HD static PrefilterStride make(const DepthBlur& blur, float depth_per_index, float depth_shift,
                                      float kernel_voxels, float step_voxels, int max_stride) {
    PrefilterStride st;
    st.blur = blur;
    st.sharpest = blur.k > 0.f ? blur.focus / blur.k : -1.f;
    st.depth_per_index = depth_per_index;
    st.depth_shift = depth_shift;
    st.kernel_voxels = kernel_voxels;
    st.step_voxels = step_voxels;
    while (st.max_log2 < kPrefilterMaxStrideLog2 && (2 << st.max_log2) <= max_stride) ++st.max_log2;
    return st;
  }

  // Whether the block of 2^L segments from global grid index g0 fits: the footprint, at the least blur anywhere in
  // the block and at its nearest depth (a lower bound over the block), spans kPrefilterStridesPerFootprint blocks.
  // The least blur lies at the point nearest to the ray's focus depth (the level falls towards it and grows beyond).
  FDVR_HD FDVR_INLINE bool fits(int g0, int L) const {
    // Both ends from the index, so a block's end is the same float as its second half's end.
    const float La = (float(g0) + depth_shift) * depth_per_index;
    const float Lb = (float(g0 + (1 << L)) + depth_shift) * depth_per_index;
    if (!(La > 0.f)) return false;
    const float least = sharpest > 0.f ? clampf(sharpest, La, Lb) : Lb;
    const int n = blur.level(least);
    if (n <= 1) return false;
    return prefilter_footprint(n, kernel_voxels * La) >= kPrefilterStridesPerFootprint * float(1 << L) * step_voxels;
  }
  // The first grid index of the stride that holds index g.
  FDVR_HD FDVR_INLINE int start_of(int g) const {
    int L = 0;
    while (L < max_log2 && fits(g & ~((2 << L) - 1), L + 1)) ++L;
    return g & ~((1 << L) - 1);
  }
  // The segments in the stride that starts at index g (a start that start_of gave, or the end of a stride).
  FDVR_HD FDVR_INLINE int segments_from(int g) const {
    int L = 0;
    while (L < max_log2 && (g & ((2 << L) - 1)) == 0 && fits(g, L + 1)) ++L;
    return 1 << L;
  }
};

}  // namespace fdvr
