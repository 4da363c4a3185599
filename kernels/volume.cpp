#include "volume.h"

#include <limits>

#include "host_buffer.h"

namespace fdvr {

void allocate_voxels(Volume& v, float fill) { resize_fresh(v.voxels, v.voxel_count(), fill); }

void quantize_u16(const Volume& v, float lo, float hi, std::vector<uint16_t>& out) {
  const float to_q = 65535.f / (hi - lo);
  resize_fresh<uint16_t>(out, v.voxels.size(), 0);
  const float* in = v.voxels.data();
  uint16_t* q = out.data();
  const long long n = static_cast<long long>(out.size());
#pragma omp parallel for schedule(static)
  for (long long i = 0; i < n; ++i) q[i] = uint16_t(clampf((in[i] - lo) * to_q + 0.5f, 0.f, 65535.f));
}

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
  float l = std::numeric_limits<float>::max(), h = std::numeric_limits<float>::lowest();
  const float* x = v.voxels.data();
  const long long n = static_cast<long long>(v.voxels.size());
  // Every open and every TF bake reads the whole volume here (134 M values for a 500-slice series): in parallel.
#pragma omp parallel for reduction(min : l) reduction(max : h) schedule(static)
  for (long long i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) continue;
    l = x[i] < l ? x[i] : l;
    h = x[i] > h ? x[i] : h;
  }
  lo = l;
  hi = h;
  if (lo > hi) lo = hi = 0.f;
}

Volume downsample(const Volume& v, int f) {
  Volume r;
  r.dims = {(v.dims.x + f - 1) / f, (v.dims.y + f - 1) / f, (v.dims.z + f - 1) / f};
  r.units = v.units;
  r.source = v.source + " (downsampled " + std::to_string(f) + "x)";
  const float c = 0.5f * float(f - 1);
  r.index_to_patient.A = v.index_to_patient.A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.index_to_patient.A.m[i][j] *= float(f);
  r.index_to_patient.t = v.index_to_patient.point({c, c, c});
  allocate_voxels(r);
  for (int k = 0; k < r.dims.z; ++k)
    for (int j = 0; j < r.dims.y; ++j)
      for (int i = 0; i < r.dims.x; ++i) {
        double sum = 0.0;
        int n = 0;
        for (int dk = 0; dk < f && k * f + dk < v.dims.z; ++dk)
          for (int dj = 0; dj < f && j * f + dj < v.dims.y; ++dj)
            for (int di = 0; di < f && i * f + di < v.dims.x; ++di, ++n) sum += v.at(i * f + di, j * f + dj, k * f + dk);
        r.voxels[r.index(i, j, k)] = float(sum / n);
      }
  return r;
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
