// The study's click: which patient-space point lies under a point of the rendered image. Pick-to-focus's
// depth (first_hit_depth, the renderer's own ray setup and classification, full focus) along the camera
// ray through that pixel, turned into a 3D point. The expert mark and the reader's click are both stored
// this way, so "distance in mm" survives another resolution or display aspect.
#pragma once

#include <array>
#include <optional>

#include "kernels/render_params.h"
#include "kernels/transfer_function.h"
#include "kernels/volume.h"

namespace fdvr {

struct StudyPick {
  std::optional<std::array<double, 3>> patient_mm;  // empty: the ray stays transparent (background)
  double depth_mm = 0;        // camera depth of the hit (0 when none)
  double mm_per_pixel = 0;    // image-plane size of one pixel at that depth (0 when none): circle drawing
};

// (u, v): normalized image point, (0,0) top-left, (1,1) bottom-right of p's image.
StudyPick pick_patient_point(const RenderParams& p, const Volume& volume, const TransferTable& table, double u,
                             double v, float threshold = 0.3f);

}  // namespace fdvr
