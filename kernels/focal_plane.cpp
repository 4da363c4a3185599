#include "focal_plane.h"

#include <algorithm>
#include <cmath>

namespace fdvr {

FocalPlaneFit fit_focal_plane(const Camera& cam, Vec3 a, Vec3 b, float limit_deg) {
  FocalPlaneFit fit;
  // Camera coordinates: X right, Y up, Z depth. The plane Z = L + X sy + Y sx holds both points when
  //   (Xb - Xa) sy + (Yb - Ya) sx = Zb - Za,
  // a line in the (sx, sy) plane of slopes; L then follows from either point.
  auto to_cam = [&](Vec3 p) {
    Vec3 d = p - cam.position;
    return Vec3{dot(d, cam.right), dot(d, cam.up), dot(d, cam.forward)};
  };
  const Vec3 pa = to_cam(a), pb = to_cam(b);
  if (!(pa.z > 0.f) || !(pb.z > 0.f)) {
    fit.problem = "a point lies at or behind the camera";
    return fit;
  }
  // Two points on (nearly) one line of sight: every plane through them passes (nearly) through the lens.
  const double du = double(pb.x) / pb.z - double(pa.x) / pa.z, dv = double(pb.y) / pb.z - double(pa.y) / pa.z;
  if (std::hypot(du, dv) < 2.0 * double(cam.pixel_pitch)) {
    fit.problem = "the two points are less than 2 pixels apart in the image (one line of sight)";
    return fit;
  }
  const double dx = double(pb.x) - pa.x, dy = double(pb.y) - pa.y, dz = double(pb.z) - pa.z;
  const double T = std::tan(double(limit_deg) * 3.14159265358979323846 / 180.0);
  const double nn = dx * dx + dy * dy;
  // Least tilted solution: (sx, sy) parallel to (dy, dx), the segment's direction across the image.
  double sx = dz * dy / nn, sy = dz * dx / nn;
  fit.through_both = true;
  if (std::fabs(sx) > T || std::fabs(sy) > T) {
    // Along the solution line s(t) = s0 + t w, the part inside the box |sx|, |sy| <= T, nearest to s0.
    const double len = std::sqrt(nn), wx = -dx / len, wy = dy / len;
    double lo = -1e300, hi = 1e300;
    bool empty = false;
    const double s0[2] = {sx, sy}, w[2] = {wx, wy};
    for (int i = 0; i < 2; ++i) {
      if (std::fabs(w[i]) < 1e-15) {
        if (std::fabs(s0[i]) > T) empty = true;
        continue;
      }
      double t0 = (-T - s0[i]) / w[i], t1 = (T - s0[i]) / w[i];
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    }
    if (!empty && lo <= hi) {
      const double t = std::clamp(0.0, lo, hi);
      sx = std::clamp(sx + t * wx, -T, T);
      sy = std::clamp(sy + t * wy, -T, T);
    } else {
      const double scale = T / std::max(std::fabs(sx), std::fabs(sy));
      sx *= scale;
      sy *= scale;
      fit.through_both = false;
      fit.problem = "the points are steeper in depth than the tilt limit (" + std::to_string(int(limit_deg)) +
                    " degrees) allows: the plane passes through their midpoint at the largest tilt";
    }
  }
  // Through the midpoint: exact for both points when through_both, the best compromise otherwise.
  const double mx = 0.5 * (double(pa.x) + pb.x), my = 0.5 * (double(pa.y) + pb.y), mz = 0.5 * (double(pa.z) + pb.z);
  const double L = mz - mx * sy - my * sx;
  if (!(L > 0.0) || !std::isfinite(L)) {
    fit = FocalPlaneFit{};
    fit.problem = "the plane through these points crosses the view axis at or behind the camera";
    return fit;
  }
  const double deg = 180.0 / 3.14159265358979323846;
  fit.focus_mm = float(L);
  fit.tilt_x_deg = float(std::atan(sx) * deg);
  fit.tilt_y_deg = float(std::atan(sy) * deg);
  return fit;
}

}  // namespace fdvr
