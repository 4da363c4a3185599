// Thin-lens circle of confusion and blur levels (design section 2).
#pragma once

#include "common.h"

namespace fdvr {

struct LensParams {
  float aperture_mm = 0.f;     // Phi, aperture diameter
  float focus_mm = 500.f;      // L, focus distance along the view axis
  float half_range_mm = 0.f;   // h, half width of the in-focus band around L
  float blur_scale = 1.f;      // the thesis's "blur power"
  float pixel_pitch = 0.f;     // 2 tan(fov/2) / W: image-plane pixel size at unit depth
  int n_max = 30;              // largest kernel size
  // Tilted plane of focus (focal_plane.h; kernels/DESIGN.md). 0, 0, 1 is the plane parallel to the image.
  float tilt_slope_x = 0.f;    // tan(tilt_x): the plane's depth grows by this per unit of image height
  float tilt_slope_y = 0.f;    // tan(tilt_y): the plane's depth grows by this per unit of image width
  float band_scale = 1.f;      // sqrt(1 + sx^2 + sy^2): the in-focus slab's half width h, in depth, is h * this
};

// Circle of confusion in image pixels for a sample at camera depth Lp (mm along the view axis):
//   c_px = Phi * max(0, |Lp - L| - h) / (Lp * L) / pixel_pitch.
// Magnification cancels (see design 2), so the focal length only matters for validating L > f.
// Extreme cases are defined, not left to floating point:
//   Phi <= 0       -> 0 (in focus everywhere; the dispatcher also bypasses DoF entirely);
//   Lp <= 0        -> +inf (a sample at or behind the lens is maximally blurred: the limit Lp -> 0+);
//   L huge/tiny    -> computed as (excess / L) / Lp, which neither overflows nor divides inf by inf.
FDVR_HD FDVR_INLINE float coc_pixels(const LensParams& lens, float Lp) {
  if (!(lens.aperture_mm > 0.f)) return 0.f;
  if (!(Lp > 0.f)) return INFINITY;
  float excess = fabsf(Lp - lens.focus_mm) - lens.half_range_mm;
  if (!(excess > 0.f)) return 0.f;
  float angular = (excess / lens.focus_mm) / Lp;  // = |Lp - L| / (Lp L), the aperture's angular spread / Phi
  return lens.aperture_mm * angular / lens.pixel_pitch;
}

// Kernel size n in [1, n_max]: n = clamp(1 + round(blur_scale * c_px), 1, n_max). NaN and inf clamp to n_max.
FDVR_HD FDVR_INLINE int blur_level_from_coc(float c_px, float blur_scale, int n_max) {
  float c = blur_scale * c_px;
  if (!(c < float(n_max))) return n_max;  // also catches NaN and +inf
  if (!(c > 0.f)) return 1;
  int n = 1 + int(c + 0.5f);
  return n > n_max ? n_max : n;
}

// The DoF blur level along one ray, with the lens's constants folded once per ray: a ray-cast step pays one
// division where coc_pixels pays three (the level is on the dependent chain from a step's depth to its kernel
// fetch). It is coc_pixels_tilted (focal_plane.h) with k and the band's scale fixed, regrouped:
//   n = 1 + round(blur_scale * Phi / (L * pitch) * max(0, |k Lp - L| - h * band) / Lp),
// so it can differ from blur_level_from_coc(coc_pixels(...)) only for a sample within float rounding of a level
// boundary. Every caller that needs a level (the rays, the blur margin, the bench's face levels) goes through
// this, so they agree on every sample. The extreme cases are those of coc_pixels: no aperture -> 1; Lp <= 0 or
// NaN -> n_max; a huge or tiny focus distance gives a finite or infinite (clamped) circle, never NaN.
struct DepthBlur {
  float k = 1.f;       // the ray's focus depth scale (focal_plane.h); 1 for an untilted lens
  float focus = 0.f;   // L
  float band = 0.f;    // h * band_scale: the in-focus slab's half width in depth
  float scale = 0.f;   // blur_scale * Phi / L / pitch: pixels of blur per unit of excess / Lp
  int n_max = 1;
  bool on = false;     // false: no aperture, every sample is sharp

  FDVR_HD static DepthBlur make(const LensParams& lens, float k, float band_scale) {
    DepthBlur b;
    b.on = lens.aperture_mm > 0.f;
    b.k = k;
    b.focus = lens.focus_mm;
    b.band = lens.half_range_mm * band_scale;
    // Divided in this order so a huge L gives 0 and a tiny one +inf, as coc_pixels's (excess / L) / Lp does.
    b.scale = ((lens.blur_scale * lens.aperture_mm) / lens.focus_mm) / lens.pixel_pitch;
    b.n_max = lens.n_max;
    return b;
  }
  // blur_level_from_coc(scale * excess / Lp, 1, n_max) with the special cases above, written as selects instead of
  // early returns: every step of a DoF ray runs this, and the branches and their reconvergence cost the GPU more
  // issue slots than the selects (the loop is issue-bound). Same level for every input, NaN and infinities included
  // (tested against the branch-by-branch form).
  FDVR_HD FDVR_INLINE int level(float Lp) const {
    if (!on) return 1;
    const float excess = fabsf(k * Lp - focus) - band;
    const float c = scale * excess / Lp;  // blur_scale is in `scale` already
    // Clamped before the conversion so no input converts out of int's range; equal to c wherever it is used.
    const float cc = fminf(fmaxf(c, 0.f), float(n_max));
    int n = 1 + int(cc + 0.5f);
    n = n > n_max ? n_max : n;
    if (!(c < float(n_max))) n = n_max;  // also NaN and +inf
    if (!(excess > 0.f)) n = 1;          // within the in-focus band
    if (!(Lp > 0.f)) n = n_max;          // at or behind the lens (and NaN): the limit Lp -> 0+
    return n;
  }
};

FDVR_HD FDVR_INLINE int dof_blur_level(const LensParams& lens, float Lp) {
  return DepthBlur::make(lens, 1.f, 1.f).level(Lp);
}

// DoF + TFBB rule (Algorithm 4.1): a sample blurred by TFBB keeps its TFBB level; a sample in focus by TFBB
// takes the DoF blur of its depth.
FDVR_HD FDVR_INLINE int combined_blur_level(int tfbb_level, int dof_level) {
  return tfbb_level > 1 ? tfbb_level : dof_level;
}

}  // namespace fdvr
