#include "adaptive_quality.h"

#include <algorithm>
#include <cmath>

namespace fdvr {

QualityLevel AdaptiveQuality::update(const QualityLevel& at, double ms) {
  if (!(ms > 0) || !std::isfinite(ms)) return level_;
  const double full = ms * double(at.step_factor) / (double(at.scale) * double(at.scale));
  full_ms_ = full_ms_ < 0 ? full : 0.6 * full_ms_ + 0.4 * full;  // exponential smoothing
  // Largest scale (then smallest step factor) whose predicted time fits the target.
  double s = std::sqrt(target_ms_ / full_ms_);
  double k = 1.0;
  if (s < min_scale_) {
    s = min_scale_;
    k = std::min<double>(max_step_, full_ms_ * s * s / target_ms_);
  }
  s = std::clamp(s, double(min_scale_), 1.0);
  // Quantize the scale to 1/32 steps so the texture is not reallocated every frame.
  s = std::max<double>(min_scale_, std::floor(s * 32.0) / 32.0);
  level_ = {float(s), float(std::max(1.0, k))};
  return level_;
}

}  // namespace fdvr
