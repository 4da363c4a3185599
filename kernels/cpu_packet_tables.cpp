// The packet caster's data: the 16-bit volume and the direct transfer table (cpu_packet.h).
#include <algorithm>
#include <cmath>

#include "cpu_packet.h"
#include "host_buffer.h"
#include "raycast.h"

namespace fdvr {

void Volume16::build(const Volume& v) {
  nx = v.dims.x;
  ny = v.dims.y;
  nz = v.dims.z;
  const int64_t px = int64_t(nx) + 1, py = int64_t(ny) + 1, pz = int64_t(nz) + 1;
  // Gathers take 32-bit byte offsets: the padded array (2 bytes a code) must stay below 2^31 bytes.
  fits = nx > 0 && ny > 0 && nz > 0 && px * py * pz < (int64_t(1) << 30) - 4;
  codes.clear();
  if (!fits) return;
  row = px;
  slice = px * py;
  float vlo, vhi;
  value_range(v, vlo, vhi);
  if (!(vhi > vlo)) vhi = vlo + 1.f;
  lo = vlo;
  scale = float(65535.0 / (double(vhi) - double(vlo)));
  resize_fresh<uint16_t>(codes, size_t(px * py * pz) + 2, 0);  // +2: a 32-bit load at the last code stays inside
  const float* src = v.voxels.data();
  const float s = scale, l = lo;
#pragma omp parallel for schedule(static)
  for (int64_t k = 0; k < pz; ++k) {
    const int64_t kk = std::min<int64_t>(k, nz - 1);
    for (int64_t j = 0; j < py; ++j) {
      const int64_t jj = std::min<int64_t>(j, ny - 1);
      const float* in = src + (kk * ny + jj) * nx;
      uint16_t* out = codes.data() + k * slice + j * row;
      for (int64_t i = 0; i < px; ++i) {
        const float u = std::nearbyint((in[std::min<int64_t>(i, nx - 1)] - l) * s);
        out[i] = uint16_t(std::clamp(u, 0.f, 65535.f));
      }
    }
  }
}

// Whether the reference opacity is exactly 0 somewhere in the value interval [a, b]: the baked table is piecewise
// linear and non-negative, so it is 0 somewhere there iff it is 0 at an end or at a table entry inside.
static bool reaches_zero(const TransferTableView& tf, float a, float b) {
  if (classify(tf, a, tf.nominal_ds).a == 0.f || classify(tf, b, tf.nominal_ds).a == 0.f) return true;
  const int i0 = std::max(0, int(std::ceil((a - tf.v0) * tf.inv_dv)));
  const int i1 = std::min(tf.size - 1, int(std::floor((b - tf.v0) * tf.inv_dv)));
  for (int i = i0; i <= i1; ++i)
    if (nominal_alpha(tf.rgba_nominal[i].w) == 0.f) return true;
  return false;
}

void DirectTable::build(const TransferTableView& tf, const Volume16& vol, float step) {
  alpha.resize(kDirectTableSize);
  r.resize(kDirectTableSize);
  g.resize(kDirectTableSize);
  b.resize(kDirectTableSize);
  sigma.resize(kDirectTableSize);
  step_mm = step;
  const float bin_codes = float(1 << kDirectTableShift);
  for (int m = 0; m < kDirectTableSize; ++m) {
    const float code = (float(m) + 0.5f) * bin_codes;
    const float v = vol.lo + code / vol.scale;
    // The reference classification at the bin's centre; tf.rgba_nominal holds the frame's full-step opacity.
    const Sample s = classify(tf, v, tf.nominal_ds);
    alpha[m] = s.a;
    r[m] = s.c.x;
    g[m] = s.c.y;
    b[m] = s.c.z;
    // Extinction for the clipped first and last segments, interpolated exactly as classify does.
    float f = clampf((v - tf.v0) * tf.inv_dv, 0.f, float(tf.size - 1));
    int i = std::min(int(f), tf.size - 2);
    sigma[m] = lerpf(tf.rgb_sigma[i].w, tf.rgb_sigma[i + 1].w, f - float(i));
    // A bin that touches a value the reference makes fully transparent is transparent: then every sample the
    // reference composites with opacity exactly 0 (those empty-space skipping may drop) is 0 here too, and
    // skipping never changes this caster's image either. The bin is widened by one code on each side for the
    // 16-bit rounding of the sample value.
    const float a_lo = vol.lo + (float(m) * bin_codes - 1.f) / vol.scale;
    const float a_hi = vol.lo + (float(m + 1) * bin_codes + 1.f) / vol.scale;
    if (reaches_zero(tf, a_lo, a_hi)) alpha[m] = sigma[m] = 0.f;
  }
}

#if !defined(FOCUSDVR_HAVE_HWY)
// Built without Highway: the packet caster is absent and the reference caster renders every frame.
uint64_t render_packet_tile(const PacketFrame&, int, int, int, int) { return 0; }
std::string packet_caster_target() { return "none (built without Highway)"; }
std::vector<int64_t> packet_caster_targets() { return {}; }
#endif

bool packet_caster_renders(const RenderParams& p, const KernelVariant& variant, const Volume16& vol,
                           const TransferTableView& tf) {
#if !defined(FOCUSDVR_HAVE_HWY)
  return false;
#endif
  const float bin_width = float(1 << kDirectTableShift) / vol.scale, entry_width = 1.f / tf.inv_dv;
  return !p.cpu_reference_path && vol.fits && variant.sampling == KernelSampling::None && !variant.shading &&
         !p.fbcc.on() && bin_width <= entry_width * 1.0001f;
}

}  // namespace fdvr
