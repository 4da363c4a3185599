#include "study_pick.h"

#include <algorithm>
#include <cmath>

#include "kernels/pick.h"

namespace fdvr {

StudyPick pick_patient_point(const RenderParams& p, const Volume& volume, const TransferTable& table, double u,
                             double v, float threshold) {
  StudyPick out;
  const Camera& c = p.camera;
  if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1) || c.width <= 0 || c.height <= 0) return out;
  // The pixel that contains the point (u = 1 is the last column's right edge, so it belongs to that column).
  const int ix = std::min(c.width - 1, int(u * c.width)), iy = std::min(c.height - 1, int(v * c.height));
  CpuSampler sampler{volume.voxels.data(), volume.dims.x, volume.dims.y, volume.dims.z};
  const float depth = first_hit_depth(p, sampler, table.view(), float(ix) + 0.5f, float(iy) + 0.5f, threshold);
  if (!(depth > 0)) return out;
  // The same un-normalized ray direction as setup_ray: its component along the view axis is 1, so the point
  // at camera depth D is position + d * D.
  const Vec3 d = c.forward + c.right * ((float(ix) + 0.5f - 0.5f * float(c.width)) * c.pixel_pitch) +
                 c.up * ((0.5f * float(c.height) - float(iy) - 0.5f) * c.pixel_pitch);
  const Vec3 x = c.position + d * depth;
  out.patient_mm = std::array<double, 3>{x.x, x.y, x.z};
  out.depth_mm = depth;
  out.mm_per_pixel = double(c.pixel_pitch) * depth;
  return out;
}

}  // namespace fdvr
