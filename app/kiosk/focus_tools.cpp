#include "focus_tools.h"

#include <cmath>
#include <cstdio>

#include "kernels/pick.h"

namespace fdvr {

float pick_focus_depth(const RenderParams& p, const Volume& v, const TransferTable& table, float px, float py,
                       float threshold) {
  if (px < 0 || py < 0 || px >= float(p.camera.width) || py >= float(p.camera.height)) return -1.f;
  CpuSampler sampler{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  return first_hit_depth(p, sampler, table.view(), px, py, threshold);
}

FocusAlong::Result FocusAlong::pick(const RenderParams& p, const Volume& v, const TransferTable& table, float px,
                                    float py, float threshold) {
  Result r;
  Vec3 point;
  CpuSampler sampler{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  const bool inside = px >= 0 && py >= 0 && px < float(p.camera.width) && py < float(p.camera.height);
  if (!inside || !first_hit_point(p, sampler, table.view(), px, py, &point, threshold)) {
    r.message = "focus along: nothing opaque there";
    return r;
  }
  if (!first_) {
    first_ = point;
    r.message = "focus along: first point kept, pick the second";
    return r;
  }
  r.fit = fit_focal_plane(p.camera, *first_, point);
  first_.reset();
  r.plane = r.fit.focus_mm > 0.f;
  char buf[96];
  std::snprintf(buf, sizeof buf, "focus along: %.0f mm, tilt %.1f / %.1f deg", r.fit.focus_mm, r.fit.tilt_x_deg,
                r.fit.tilt_y_deg);
  if (!r.plane) r.message = "focus along: " + r.fit.problem;
  else r.message = r.fit.problem.empty() ? std::string(buf) : buf + (" (" + r.fit.problem + ")");
  return r;
}

double FocusSweep::focus_at(std::int64_t now_ns) const {
  const double t = double(now_ns - t0_) * 1e-9;
  return centre_ + 0.5 * band_ * std::sin(2.0 * M_PI * rate_ * t);
}

}  // namespace fdvr
