#include "stability_util.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdvr::stability {

Volume box_volume(Int3 dims, Vec3 spacing, float value) {
  Volume v;
  v.dims = dims;
  v.index_to_patient.A.m[0][0] = spacing.x;
  v.index_to_patient.A.m[1][1] = spacing.y;
  v.index_to_patient.A.m[2][2] = spacing.z;
  v.index_to_patient.t = {-0.5f * spacing.x * float(dims.x - 1), -0.5f * spacing.y * float(dims.y - 1),
                          -0.5f * spacing.z * float(dims.z - 1)};
  v.voxels.assign(v.voxel_count(), value);
  v.units = "raw";
  v.source = "stability-test";
  return v;
}

TransferTable constant_sigma_table(double sigma, Vec3 color) {
  TransferFunction tf;
  tf.units = "raw";
  Material m;
  m.name = "constant";
  m.color = color;
  float a0 = 1.f;
  if (std::isfinite(sigma)) {
    tf.reference_step_mm = float(1.0 / sigma);
    a0 = float(-std::expm1(-1.0));
  }
  m.opacity = {{0.5f, a0}, {1.5f, a0}};
  tf.materials.push_back(m);
  return bake(tf, 0.f, 2.f, 4096);
}

double table_sigma_at(const TransferTable& t, float value) {
  TransferTableView view = t.view();
  float f = std::clamp((value - view.v0) * view.inv_dv, 0.f, float(view.size - 1));
  int i = std::min(int(f), view.size - 2);
  float w = f - float(i);
  return double(lerpf(view.rgb_sigma[i].w, view.rgb_sigma[i + 1].w, w));
}

RenderParams camera_params(const Volume& v, Vec3 position, Vec3 forward, float fov_deg, int width, int height,
                           float step_mm) {
  RenderParams p;
  Camera& c = p.camera;
  c.position = position;
  c.forward = normalize(forward);
  Vec3 hint = std::fabs(c.forward.y) < 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
  c.right = normalize(cross(c.forward, hint));
  c.up = cross(c.right, c.forward);
  c.width = width;
  c.height = height;
  c.pixel_pitch = 2.f * std::tan(0.5f * fov_deg * 3.14159265358979f / 180.f) / float(width);
  p.dims = v.dims;
  invert(v.index_to_patient, p.patient_to_index);
  p.crop_lo = {-0.5f, -0.5f, -0.5f};
  p.crop_hi = {float(v.dims.x) - 0.5f, float(v.dims.y) - 0.5f, float(v.dims.z) - 0.5f};
  p.lens.pixel_pitch = c.pixel_pitch;
  p.background = {0, 0, 0, 0};
  p.early_termination = 1.f;
  p.jitter = false;
  p.step_mm = step_mm;
  p.max_steps = 1 << 24;
  return p;
}

void pixel_direction(const RenderParams& p, int px, int py, double dir[3]) {
  const Camera& c = p.camera;
  double sx = (double(px) + 0.5 - 0.5 * double(c.width)) * double(c.pixel_pitch);
  double sy = (0.5 * double(c.height) - double(py) - 0.5) * double(c.pixel_pitch);
  double d[3] = {c.forward.x + c.right.x * sx + c.up.x * sy, c.forward.y + c.right.y * sx + c.up.y * sy,
                 c.forward.z + c.right.z * sx + c.up.z * sy};
  double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (int a = 0; a < 3; ++a) dir[a] = d[a] / len;
}

double float_model_tolerance(double sigma, double steps, double t_exit) {
  return 1e-6 + steps * (1.2e-7 + sigma * 2.4e-7 * std::fabs(t_exit));
}

double chord_mm(const Volume& v, const double origin[3], const double dir[3], double* t_exit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double s = double(v.index_to_patient.A.m[a][a]), off = double(v.index_to_patient.t[a]);
    double lo = off - 0.5 * s, hi = off + (double(v.dims[a]) - 0.5) * s;
    if (std::fabs(dir[a]) < 1e-300) {
      if (origin[a] < lo || origin[a] > hi) return 0.0;
      continue;
    }
    double ta = (lo - origin[a]) / dir[a], tb = (hi - origin[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t_exit) *t_exit = t1 > t0 ? t1 : 0.0;
  return t1 > t0 ? t1 - t0 : 0.0;
}

Rendered render_cpu(const Volume& v, const TransferTable& t, const RenderParams& p, int frames) {
  auto r = make_renderer(Backend::Cpu);
  r->set_volume(v);
  r->set_transfer(t);
  Rendered out;
  RenderParams q = p;
  for (int k = 0; k < frames; ++k) {
    q.frame = uint32_t(k);
    r->render(q, k > 0, k == 0 ? &out.stats : nullptr);
  }
  r->read_image(out.image);
  return out;
}

size_t count_bad_pixels(const Image& img, float lo, float hi) {
  size_t bad = 0;
  for (const Vec4& c : img.pixels) {
    for (float x : {c.x, c.y, c.z, c.w})
      if (!std::isfinite(x) || x < lo || x > hi) {
        ++bad;
        break;
      }
  }
  return bad;
}

}  // namespace fdvr::stability
