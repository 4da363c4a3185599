#include "volume.h"

#include <limits>

namespace fdvr {

std::size_t sanitize_voxels(Volume& v) {
  float lo = std::numeric_limits<float>::max();
  std::size_t bad = 0;
  for (float x : v.voxels) {
    if (std::isfinite(x)) lo = x < lo ? x : lo;
  }
  if (lo == std::numeric_limits<float>::max()) lo = 0.f;  // nothing finite at all
  for (float& x : v.voxels) {
    if (!std::isfinite(x)) {
      x = lo;
      ++bad;
    }
  }
  return bad;
}

void value_range(const Volume& v, float& lo, float& hi) {
  lo = std::numeric_limits<float>::max();
  hi = std::numeric_limits<float>::lowest();
  for (float x : v.voxels) {
    if (!std::isfinite(x)) continue;
    lo = x < lo ? x : lo;
    hi = x > hi ? x : hi;
  }
  if (lo > hi) lo = hi = 0.f;
}

bool invert(const Affine& a, Affine& inv) {
  const auto& m = a.A.m;
  double det = double(m[0][0]) * (double(m[1][1]) * m[2][2] - double(m[1][2]) * m[2][1]) -
               double(m[0][1]) * (double(m[1][0]) * m[2][2] - double(m[1][2]) * m[2][0]) +
               double(m[0][2]) * (double(m[1][0]) * m[2][1] - double(m[1][1]) * m[2][0]);
  if (!(std::fabs(det) > 1e-30)) return false;
  double id = 1.0 / det;
  auto& r = inv.A.m;
  r[0][0] = float((double(m[1][1]) * m[2][2] - double(m[1][2]) * m[2][1]) * id);
  r[0][1] = float((double(m[0][2]) * m[2][1] - double(m[0][1]) * m[2][2]) * id);
  r[0][2] = float((double(m[0][1]) * m[1][2] - double(m[0][2]) * m[1][1]) * id);
  r[1][0] = float((double(m[1][2]) * m[2][0] - double(m[1][0]) * m[2][2]) * id);
  r[1][1] = float((double(m[0][0]) * m[2][2] - double(m[0][2]) * m[2][0]) * id);
  r[1][2] = float((double(m[0][2]) * m[1][0] - double(m[0][0]) * m[1][2]) * id);
  r[2][0] = float((double(m[1][0]) * m[2][1] - double(m[1][1]) * m[2][0]) * id);
  r[2][1] = float((double(m[0][1]) * m[2][0] - double(m[0][0]) * m[2][1]) * id);
  r[2][2] = float((double(m[0][0]) * m[1][1] - double(m[0][1]) * m[1][0]) * id);
  inv.t = -(inv.A * a.t);
  return true;
}

}  // namespace fdvr
