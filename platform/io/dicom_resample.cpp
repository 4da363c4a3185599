#include "platform/io/dicom_resample.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <spdlog/spdlog.h>

#include "platform/error.h"
#include "platform/io/value_mapping.h"

namespace fdvr {
namespace {

Point3d sub(const Point3d& a, const Point3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point3d add_scaled(const Point3d& a, const Point3d& b, double s) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
double dot(const Point3d& a, const Point3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point3d cross(const Point3d& a, const Point3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Point3d& a) { return std::sqrt(dot(a, a)); }
Point3d unit(const Point3d& a) {
  double l = norm(a);
  return {a[0] / l, a[1] / l, a[2] / l};
}

Point3d slice_normal(const DicomStack& s) { return unit(cross(s.row_dir, s.col_dir)); }

void set_column(Affine& a, int c, const Point3d& v) {
  for (int r = 0; r < 3; ++r) a.A.m[r][c] = static_cast<float>(v[r]);
}

// Bilinear sample of one slice at pixel coordinates (x = column, y = row). A slice covers its pixels'
// whole extent, so points up to half a pixel beyond the outer pixel centres take the edge value.
bool sample_slice(const DicomSlice& s, int cols, int rows, double x, double y, float& out) {
  if (x < -0.5 || y < -0.5 || x > cols - 0.5 || y > rows - 0.5) return false;
  x = std::clamp(x, 0.0, double(cols - 1));
  y = std::clamp(y, 0.0, double(rows - 1));
  int x0 = std::min(static_cast<int>(x), cols - 1), y0 = std::min(static_cast<int>(y), rows - 1);
  int x1 = std::min(x0 + 1, cols - 1), y1 = std::min(y0 + 1, rows - 1);
  double fx = x - x0, fy = y - y0;
  const float* v = s.values.data();
  auto at = [&](int xi, int yi) { return double(v[static_cast<std::size_t>(yi) * cols + xi]); };
  double top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * fx;
  double bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * fx;
  out = static_cast<float>(top + (bottom - top) * fy);
  return true;
}

}  // namespace

StackGeometry sort_and_measure(DicomStack& stack) {
  Point3d n = slice_normal(stack);
  std::stable_sort(stack.slices.begin(), stack.slices.end(), [&](const DicomSlice& a, const DicomSlice& b) {
    return dot(a.position, n) < dot(b.position, n);
  });
  StackGeometry g;
  const auto& s = stack.slices;
  if (s.size() < 2) return g;
  g.min_gap = std::numeric_limits<double>::max();
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    double gap = dot(sub(s[k + 1].position, s[k].position), n);
    if (gap < 1e-3)
      throw InputError(stack.source + ": slices " + s[k].file + " and " + s[k + 1].file +
                       " lie at the same position along the slice normal (" + std::to_string(gap) +
                       " mm apart); is this more than one acquisition in one series?");
    g.min_gap = std::min(g.min_gap, gap);
    g.max_gap = std::max(g.max_gap, gap);
  }
  for (const auto& slice : s) {
    Point3d d = sub(slice.position, s[0].position);
    Point3d in_plane = add_scaled(d, n, -dot(d, n));
    g.max_in_plane_offset = std::max(g.max_in_plane_offset, norm(in_plane));
  }
  double mean_gap = dot(sub(s.back().position, s[0].position), n) / double(s.size() - 1);
  // DICOM stores positions as decimal strings with about 1e-4 mm resolution; anything well above that is real.
  g.uneven = g.max_gap - g.min_gap > std::max(0.01 * mean_gap, 1e-3);
  g.sheared = g.max_in_plane_offset > 0.02 * std::min(stack.col_spacing, stack.row_spacing);
  return g;
}

Volume stack_to_volume(DicomStack& stack, std::size_t max_bytes) {
  if (stack.slices.empty()) throw InputError(stack.source + ": no slices");
  StackGeometry g = sort_and_measure(stack);
  const Point3d u = stack.row_dir, v = stack.col_dir, n = slice_normal(stack);
  const auto& s = stack.slices;
  const int cols = stack.cols, rows = stack.rows;
  const double du = stack.col_spacing, dv = stack.row_spacing;
  const std::size_t plane = static_cast<std::size_t>(cols) * rows;

  Volume vol;
  vol.source = stack.source;
  set_column(vol.index_to_patient, 0, {u[0] * du, u[1] * du, u[2] * du});
  set_column(vol.index_to_patient, 1, {v[0] * dv, v[1] * dv, v[2] * dv});

  if (s.size() == 1 || (!g.sheared && !g.uneven)) {
    // Already a grid: keep every stored value as it is.
    check_grid_size(cols, rows, static_cast<long long>(s.size()), max_bytes, stack.source);
    Point3d step = {n[0], n[1], n[2]};
    double thickness = stack.slice_thickness > 0 ? stack.slice_thickness : 1.0;
    if (s.size() > 1) {
      step = sub(s.back().position, s[0].position);
      for (double& c : step) c /= double(s.size() - 1);
    } else {
      for (double& c : step) c *= thickness;
    }
    set_column(vol.index_to_patient, 2, step);
    vol.index_to_patient.t = {float(s[0].position[0]), float(s[0].position[1]), float(s[0].position[2])};
    vol.dims = {cols, rows, static_cast<int>(s.size())};
    allocate_voxels(vol);
    for (std::size_t k = 0; k < s.size(); ++k) std::copy(s[k].values.begin(), s[k].values.end(),
                                                         vol.voxels.begin() + k * plane);
    return vol;
  }

  // Tilt-corrected, evenly spaced grid (see the header). Work in the first slice's pixel coordinates:
  // slice k is that pixel grid shifted by (a_k, b_k) pixels in-plane and by d_k mm along n.
  std::vector<double> a(s.size()), b(s.size()), d(s.size());
  double amin = 0, amax = 0, bmin = 0, bmax = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    Point3d off = sub(s[k].position, s[0].position);
    a[k] = dot(off, u) / du;
    b[k] = dot(off, v) / dv;
    d[k] = dot(off, n);
    amin = std::min(amin, a[k]), amax = std::max(amax, a[k]);
    bmin = std::min(bmin, b[k]), bmax = std::max(bmax, b[k]);
  }
  const double eps = 1e-6;
  int i0 = static_cast<int>(std::floor(amin + eps)), i1 = static_cast<int>(std::ceil(amax + cols - 1 - eps));
  int j0 = static_cast<int>(std::floor(bmin + eps)), j1 = static_cast<int>(std::ceil(bmax + rows - 1 - eps));
  double span = d.back();
  double wanted = std::max(g.min_gap, std::min(du, dv));  // finer than the pixels would only cost memory
  long long nz = static_cast<long long>(std::ceil(span / wanted - 1e-3)) + 1;
  check_grid_size(i1 - i0 + 1, j1 - j0 + 1, nz, max_bytes, stack.source);
  const double step = span / double(nz - 1);  // <= wanted; first and last planes are the first and last slices

  float fill = std::numeric_limits<float>::max();
  for (const auto& slice : s)
    for (float x : slice.values) fill = std::min(fill, x);

  vol.dims = {i1 - i0 + 1, j1 - j0 + 1, static_cast<int>(nz)};
  set_column(vol.index_to_patient, 2, {n[0] * step, n[1] * step, n[2] * step});
  Point3d origin = add_scaled(add_scaled(s[0].position, u, i0 * du), v, j0 * dv);
  vol.index_to_patient.t = {float(origin[0]), float(origin[1]), float(origin[2])};
  allocate_voxels(vol, fill);

  const int nx = vol.dims.x, ny = vol.dims.y;
#pragma omp parallel for schedule(dynamic, 1)
  for (long long k = 0; k < nz; ++k) {
    double dk = k * step;
    // Bracketing slices: lo with d[lo] <= dk <= d[lo + 1].
    std::size_t lo = std::upper_bound(d.begin(), d.end(), dk) - d.begin();
    lo = lo == 0 ? 0 : std::min(lo - 1, s.size() - 2);
    double w = std::clamp((dk - d[lo]) / (d[lo + 1] - d[lo]), 0.0, 1.0);
    for (int j = 0; j < ny; ++j) {
      float* row = vol.voxels.data() + vol.index(0, j, static_cast<int>(k));
      double y = j0 + j;
      for (int i = 0; i < nx; ++i) {
        double x = i0 + i;
        float va = 0, vb = 0;
        bool ina = w < 1.0 && sample_slice(s[lo], cols, rows, x - a[lo], y - b[lo], va);
        bool inb = w > 0.0 && sample_slice(s[lo + 1], cols, rows, x - a[lo + 1], y - b[lo + 1], vb);
        if (w == 0.0 && ina) row[i] = va;
        else if (w == 1.0 && inb) row[i] = vb;
        else if (ina && inb) row[i] = static_cast<float>(va + (vb - va) * w);
      }
    }
  }
  double tilt = std::acos(std::clamp(dot(unit(sub(s.back().position, s[0].position)), n), -1.0, 1.0));
  spdlog::info("{}: {} slices, gantry tilt {:.1f} deg, gaps {:.2f} to {:.2f} mm: resampled to {}x{}x{} at {:.3f} mm",
               stack.source, s.size(), tilt * 180.0 / M_PI, g.min_gap, g.max_gap, nx, ny, nz, step);
  return vol;
}

}  // namespace fdvr
