#include "focus_tools.h"

#include <cmath>

#include "kernels/pick.h"

namespace fdvr {

float pick_focus_depth(const RenderParams& p, const Volume& v, const TransferTable& table, float px, float py,
                       float threshold) {
  if (px < 0 || py < 0 || px >= float(p.camera.width) || py >= float(p.camera.height)) return -1.f;
  CpuSampler sampler{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  return first_hit_depth(p, sampler, table.view(), px, py, threshold);
}

double FocusSweep::focus_at(std::int64_t now_ns) const {
  const double t = double(now_ns - t0_) * 1e-9;
  return centre_ + 0.5 * band_ * std::sin(2.0 * M_PI * rate_ * t);
}

}  // namespace fdvr
