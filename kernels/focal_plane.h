// The tilted plane of focus (Scheimpflug): the lens focuses on a plane through the point at the focus distance
// on the view axis, tilted about the image's horizontal and vertical axes, instead of on the plane parallel to
// the image. kernels/DESIGN.md derives the circle of confusion and says which lens model it is and why.
//
// In camera coordinates (X right, Y up, Z = depth along the view axis) the plane is
//   Z = L + X tan(tilt_y) + Y tan(tilt_x),
// so tilt_x > 0 puts the focus farther at the top of the image, tilt_y > 0 farther at the right. A pixel whose
// ray is (u, v, 1) (image coordinates at unit depth) meets it at depth L / k with
//   k = 1 - u tan(tilt_y) - v tan(tilt_x),
// constant along the ray, and a sample at depth Lp on that ray has the circle of confusion
//   c_px = Phi * max(0, |k Lp - L| - h * band_scale) / (Lp * L) / pixel_pitch,
// where |k Lp - L| / band_scale is the sample's perpendicular distance to the plane: the in-focus band is the
// slab of half width h around the plane. With no tilt k = 1 and band_scale = 1 exactly, and this is the
// untilted lens of lens.h bit for bit (tests/kernels/test_focal_plane.cpp checks it).
#pragma once

#include <cmath>
#include <string>

#include "common.h"
#include "lens.h"
#include "render_params.h"

namespace fdvr {

// Tilts beyond this make the plane nearly edge-on: its depth changes by tan(tilt) mm per mm across the image,
// 2.7 at 70 degrees and without bound towards 90, where the plane would contain the view axis.
constexpr float kMaxTiltDeg = 70.f;

// Sets the lens's tilt (degrees, each within +-kMaxTiltDeg; the caller validates). Zero gives exactly the
// untilted lens: slopes 0 and band_scale 1.
inline void set_focal_plane_tilt(LensParams& lens, float tilt_x_deg, float tilt_y_deg) {
  const double rad = 3.14159265358979323846 / 180.0;
  const double sx = tilt_x_deg == 0.f ? 0.0 : std::tan(double(tilt_x_deg) * rad);
  const double sy = tilt_y_deg == 0.f ? 0.0 : std::tan(double(tilt_y_deg) * rad);
  lens.tilt_slope_x = float(sx);
  lens.tilt_slope_y = float(sy);
  lens.band_scale = (sx == 0.0 && sy == 0.0) ? 1.f : float(std::sqrt(1.0 + sx * sx + sy * sy));
}

inline bool lens_is_tilted(const LensParams& lens) { return lens.tilt_slope_x != 0.f || lens.tilt_slope_y != 0.f; }

// k of pixel (px, py): the plane of focus lies at depth L / k along its ray (k <= 0: the ray never meets the
// plane in front of the lens; the formula below stays defined and physical, see DESIGN.md). The image
// coordinates are those of setup_ray (raycast.h).
FDVR_HD FDVR_INLINE float focus_depth_scale(const LensParams& lens, const Camera& c, int px, int py) {
  const float u = (float(px) + 0.5f - 0.5f * float(c.width)) * c.pixel_pitch;
  const float v = (0.5f * float(c.height) - float(py) - 0.5f) * c.pixel_pitch;
  return 1.f - u * lens.tilt_slope_y - v * lens.tilt_slope_x;
}

// The circle of confusion (pixels) of a sample at camera depth Lp on a ray with depth scale k. The same
// operations as coc_pixels (lens.h) in the same order, so k = 1, band_scale = 1 gives the same float.
FDVR_HD FDVR_INLINE float coc_pixels_tilted(const LensParams& lens, float Lp, float k) {
  if (!(lens.aperture_mm > 0.f)) return 0.f;
  if (!(Lp > 0.f)) return INFINITY;
  float excess = fabsf(k * Lp - lens.focus_mm) - lens.half_range_mm * lens.band_scale;
  if (!(excess > 0.f)) return 0.f;
  float angular = (excess / lens.focus_mm) / Lp;
  return lens.aperture_mm * angular / lens.pixel_pitch;
}

// The blur level of a DoF sample at depth Lp on a ray with depth scale k (k = focus_depth_scale(...)).
FDVR_HD FDVR_INLINE int dof_blur_level(const LensParams& lens, float Lp, float k) {
  return DepthBlur::make(lens, k, lens.band_scale).level(Lp);
}

// "Focus along": the plane of focus through two points (patient mm), e.g. the two ends of a vessel.
struct FocalPlaneFit {
  float focus_mm = 0.f;                  // L: where the plane crosses the view axis
  float tilt_x_deg = 0.f, tilt_y_deg = 0.f;
  bool through_both = false;             // false: the points need more tilt than the limit allows
  std::string problem;                   // why the fit is not exact, or why there is none ("" when fine)
};

// Of the planes through both points, the least tilted one: it also contains the image-parallel direction
// perpendicular to the segment's projection, so the focus changes only along the segment, and depth stays
// constant across it. When that needs more than `limit_deg` about an axis, the plane through both points
// within the limits that is nearest to it; when none exists (a segment steeper in depth than the limits),
// the least tilted direction scaled into the limits, through the segment's midpoint. Returns no plane
// (focus_mm = 0, `problem` says why) when the points lie on one line of sight or behind the camera.
FocalPlaneFit fit_focal_plane(const Camera& camera, Vec3 a, Vec3 b, float limit_deg = kMaxTiltDeg);

}  // namespace fdvr
