#include "transfer_function.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdvr {

namespace {
float mapped_value(const TransferFunction& tf, float value) {
  return (value - tf.width_center) * tf.width_scale + tf.width_center + tf.level_shift;
}
}  // namespace

void nominal_step_rgba(const TransferTable& t, float ds, Vec4* rgba) {
  const size_t n = t.rgb_sigma.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec4 e = t.rgb_sigma[i];
    rgba[i] = {e.x, e.y, e.z, float(-std::expm1(-double(e.w) * double(ds)))};
  }
  // Between entries the extinction is linear in the value, so the opacity f = 1 - exp(-sigma ds) against the
  // lerp of its two end values errs by at most (d sigma ds)^2 / 8 max |f''| / ds^2 = (d sigma ds)^2 / 8
  // exp(-sigma_min ds).
  for (size_t i = 0; i + 1 < n; ++i) {
    const double s0 = t.rgb_sigma[i].w, s1 = t.rgb_sigma[i + 1].w, d = std::fabs(s1 - s0) * double(ds);
    const double bound = d * d / 8.0 * std::exp(-std::min(s0, s1) * double(ds));
    if (!(bound <= kNominalAlphaError)) rgba[i].w = -1.f - rgba[i].w;
  }
}

float material_opacity(const TransferFunction& tf, const Material& m, float v) {
  const auto& pts = m.opacity;
  if (pts.empty()) return 0.f;
  // Control points move with window/level; evaluate the curve at the moved positions.
  float prev_v = mapped_value(tf, pts[0].value);
  if (v < prev_v) return 0.f;
  for (size_t i = 1; i < pts.size(); ++i) {
    float cur_v = mapped_value(tf, pts[i].value);
    if (v <= cur_v) {
      float span = cur_v - prev_v;
      float s = span > 0.f ? (v - prev_v) / span : 1.f;
      return clampf(lerpf(pts[i - 1].opacity, pts[i].opacity, s), 0.f, 1.f);
    }
    prev_v = cur_v;
  }
  return v == prev_v ? clampf(pts.back().opacity, 0.f, 1.f) : 0.f;
}

TransferTable bake(const TransferFunction& tf, float v0, float v1, int size) {
  if (size < 2) throw std::invalid_argument("transfer table needs at least 2 entries");
  if (!(v1 > v0)) v1 = v0 + 1.f;
  if (!(tf.reference_step_mm > 0.f)) throw std::invalid_argument("reference step must be positive");
  TransferTable t;
  t.v0 = v0;
  t.v1 = v1;
  t.rgb_sigma.resize(size_t(size));
  t.blur.assign(size_t(size), 1);
  t.material.assign(size_t(size), 0);
  for (int i = 0; i < size; ++i) {
    float v = v0 + (v1 - v0) * float(i) / float(size - 1);
    double transmit = 1.0, wsum = 0.0;
    Vec3 c{0, 0, 0};
    float best = 0.f;
    for (size_t m = 0; m < tf.materials.size(); ++m) {
      const Material& mat = tf.materials[m];
      float a = material_opacity(tf, mat, v);
      if (a <= 0.f) continue;
      transmit *= 1.0 - double(a);
      c = c + mat.color * a;
      wsum += a;
      if (a > best) {
        best = a;
        t.blur[size_t(i)] = uint8_t(std::clamp(mat.blur, 1, 255));
        t.material[size_t(i)] = uint8_t(m + 1);
      }
    }
    if (wsum > 0.0) c = c / float(wsum);
    double sigma = transmit <= 0.0 ? double(kMaxSigma) : -std::log(transmit) / tf.reference_step_mm;
    t.rgb_sigma[size_t(i)] = {c.x, c.y, c.z, float(std::min(sigma, double(kMaxSigma)))};
  }
  // Transparent entries take the colour of the nearest visible entry, so colour does not ramp towards black
  // where a material's opacity ramp starts (the renderer gives fully transparent samples the empty-space colour).
  int last = -1;
  for (int i = 0; i < size; ++i) {
    if (t.rgb_sigma[size_t(i)].w > 0.f) {
      for (int k = last + 1; k < i; ++k) {
        const Vec4& near = (last >= 0 && k - last <= i - k) ? t.rgb_sigma[size_t(last)] : t.rgb_sigma[size_t(i)];
        t.rgb_sigma[size_t(k)] = {near.x, near.y, near.z, 0.f};
      }
      last = i;
    }
  }
  for (int k = last + 1; last >= 0 && k < size; ++k) {
    const Vec4& near = t.rgb_sigma[size_t(last)];
    t.rgb_sigma[size_t(k)] = {near.x, near.y, near.z, 0.f};
  }
  return t;
}

}  // namespace fdvr
