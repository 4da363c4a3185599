// Focus tools for checking depth-of-field borders: pick-to-focus and the focus sweep (the lock is a plain
// toggle in the control registry, honoured there).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "kernels/focal_plane.h"
#include "kernels/render_params.h"
#include "kernels/transfer_function.h"
#include "kernels/volume.h"

namespace fdvr {

// Camera depth (mm) of the first significant opacity under pixel (px, py) of `p`'s image, found with the
// renderer's own ray setup and classification (kernels/pick.h); negative when the ray stays transparent.
float pick_focus_depth(const RenderParams& p, const Volume& volume, const TransferTable& table, float px, float py,
                       float threshold = 0.3f);

// "Focus along": the first pick keeps a point of the structure to follow, the second fits the plane of focus
// through both (fit_focal_plane). Points come from pick_focus_depth's ray: the first significant opacity.
class FocusAlong {
 public:
  struct Result {
    bool plane = false;      // a plane was fitted: set focus_distance, focus.tilt_x, focus.tilt_y from `fit`
    FocalPlaneFit fit;
    std::string message;     // for the HUD
  };
  Result pick(const RenderParams& p, const Volume& volume, const TransferTable& table, float px, float py,
              float threshold = 0.3f);
  bool waiting() const { return first_.has_value(); }  // one point picked, the second expected
  void cancel() { first_.reset(); }

 private:
  std::optional<Vec3> first_;
};

// Focus oscillating through a band: focus(t) = centre + band/2 * sin(2 pi rate t).
class FocusSweep {
 public:
  void start(double centre_mm, double band_mm, double rate_hz, std::int64_t now_ns) {
    centre_ = centre_mm;
    band_ = band_mm;
    rate_ = rate_hz;
    t0_ = now_ns;
    running_ = true;
  }
  void stop() { running_ = false; }
  bool running() const { return running_; }
  double centre() const { return centre_; }
  double band() const { return band_; }
  double focus_at(std::int64_t now_ns) const;

 private:
  double centre_ = 0, band_ = 0, rate_ = 0;
  std::int64_t t0_ = 0;
  bool running_ = false;
};

}  // namespace fdvr
