// Helpers for the stability suite: volumes, transfer tables and cameras built directly (no scene files), and
// double-precision closed forms to compare the renderer against.
#pragma once

#include <memory>

#include "kernels/image.h"
#include "kernels/render_params.h"
#include "kernels/renderer.h"
#include "kernels/transfer_function.h"
#include "kernels/volume.h"

namespace fdvr::stability {

// A volume with the given dims and (positive) spacing, axis-aligned, centred on the patient origin, every
// voxel `value`.
Volume box_volume(Int3 dims, Vec3 spacing, float value = 1.f);

// A TF of one material of constant opacity over values [0.5, 1.5], baked over [0, 2]: a voxel of value 1 has
// extinction `sigma` per mm (opacity 1 - e^-1 per reference step 1/sigma; sigma = inf gives opacity 1).
TransferTable constant_sigma_table(double sigma, Vec3 color = {1, 1, 1});
// The extinction the baked table really holds at value 1 (float rounding of the opacity): the closed forms use it.
double table_sigma_at(const TransferTable& t, float value);

// A perspective camera at `position` looking along `forward`; fov is horizontal, in degrees.
// Background transparent black, no early termination, no jitter, step `step_mm`.
RenderParams camera_params(const Volume& v, Vec3 position, Vec3 forward, float fov_deg, int width, int height,
                           float step_mm);

// The unit direction (double precision) of pixel (px, py)'s ray, as setup_ray computes it.
void pixel_direction(const RenderParams& p, int px, int py, double dir[3]);
// Length (mm) of the part of the ray origin + t dir, t >= 0, inside the volume's box [-0.5, dims - 0.5];
// `t_exit` gets the ray parameter where it leaves.
double chord_mm(const Volume& v, const double origin[3], const double dir[3], double* t_exit = nullptr);

// The float model every closed-form comparison uses. The ray caster samples each step's segment
// [tc - h, tc + h] (tc = index * step, clipped to the volume) with its length computed in float at the ray
// parameter t, so each length is off by up to ~2 ulp(t) and the N lengths do not cancel exactly; and each
// compositing step rounds once. Bound on |alpha - closed form| for extinction sigma over N steps ending at t_exit:
//   1e-6 + N (1.2e-7 + sigma * 2.4e-7 * t_exit).
double float_model_tolerance(double sigma, double steps, double t_exit);

struct Rendered {
  Image image;
  RenderStats stats;
};
Rendered render_cpu(const Volume& v, const TransferTable& t, const RenderParams& p, int frames = 1);

// Number of pixels with a NaN/Inf channel or a channel outside [lo, hi].
size_t count_bad_pixels(const Image& img, float lo = 0.f, float hi = 1.f);

}  // namespace fdvr::stability
