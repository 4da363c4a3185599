// Adaptive quality while the controls move: the internal resolution scale s (image = display * s, upscaled
// for display) and a step factor k (ray step = scene step * k) chosen so the frame time holds the target.
// The cost model is time ~ s^2 / k (pixels times samples per ray); each measured frame refines the estimate
// of the full-quality cost, smoothed so one slow frame does not make the image jump.
#pragma once

namespace fdvr {

struct QualityLevel {
  float scale = 1.f;        // internal resolution / display resolution, in [min_scale, 1]
  float step_factor = 1.f;  // ray step multiplier, in [1, max_step_factor]
};

class AdaptiveQuality {
 public:
  AdaptiveQuality(double target_ms, float min_scale, float max_step_factor)
      : target_ms_(target_ms), min_scale_(min_scale), max_step_(max_step_factor) {}

  // Reports how long a frame rendered at `level` took; returns the level for the next moving frame.
  QualityLevel update(const QualityLevel& level, double measured_ms);
  QualityLevel level() const { return level_; }
  double full_quality_estimate_ms() const { return full_ms_; }
  double target_ms() const { return target_ms_; }
  void set_target_ms(double ms) { target_ms_ = ms; }

 private:
  double target_ms_;
  float min_scale_, max_step_;
  double full_ms_ = -1;  // smoothed estimate of a frame at scale 1, step factor 1
  QualityLevel level_{0.5f, 1.f};
};

}  // namespace fdvr
