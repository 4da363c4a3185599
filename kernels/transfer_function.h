// Transfer function: named materials (value ranges with colour, opacity and a TFBB blur level), baked into a
// lookup table the ray caster reads on the CPU and the GPU alike.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common.h"

namespace fdvr {

struct ControlPoint {
  float value = 0.f;   // scalar value in the volume's units (e.g. HU)
  float opacity = 0.f; // opacity per reference step, in [0, 1]
};

struct Material {
  std::string name;
  Vec3 color{1, 1, 1};                // RGB in [0, 1], not premultiplied
  std::vector<ControlPoint> opacity;  // piecewise linear, values strictly increasing; 0 outside
  int blur = 1;                       // TFBB kernel size n in [1, n_max]; 1 = sharp
};

struct TransferFunction {
  std::vector<Material> materials;
  float reference_step_mm = 1.f;  // opacities are per this path length; per-step opacity is 1-(1-a0)^(ds/ds0)
  float level_shift = 0.f;        // window/level: shifts every control point by this many units
  float width_scale = 1.f;        // window/level: scales control points about `width_center`
  float width_center = 0.f;
  std::string units = "HU";       // units the control points are written in
};

// The baked table: entry i covers value v0 + i * (v1 - v0) / (size - 1); linear interpolation between entries.
struct TransferTableView {
  const Vec4* rgb_sigma = nullptr;  // colour and extinction per mm (sigma = -ln(1 - a0) / ds0)
  const uint8_t* blur = nullptr;    // TFBB level of the dominant material
  int size = 0;
  float v0 = 0.f, inv_dv = 1.f;
  // Per entry: the colour and the opacity 1 - exp(-sigma * nominal_ds) of the frame's step, so the common
  // full-length step needs no exponential and one table; the clipped first and last segments of a ray compute
  // theirs from sigma. Opacity interpolated between two entries is within kNominalAlphaError of the exponential
  // of the interpolated extinction, except where the extinction changes too fast between them (a steep ramp, a
  // jump to opaque): there entry i's opacity is stored as -1 - alpha, and such a pair takes the exponential.
  const Vec4* rgba_nominal = nullptr;
  float nominal_ds = -1.f;
  // The clear range, in table positions f = (v - v0) * inv_dv clamped to [0, size - 1]: f < clear_below or
  // f >= clear_above interpolates two entries that both have zero extinction, so the opacity there is exactly 0
  // and classify needs no table read. The defaults clear nothing.
  float clear_below = -1.f, clear_above = 3.0e38f;
};

// Largest per-step opacity error the interpolated table may make (see rgba_nominal): a thousandth of a display
// quantum, so even a thousand steps on one ray stay below one.
constexpr double kNominalAlphaError = 4e-6;

// An rgba_nominal entry's opacity, whether or not it marks its pair for the exponential.
FDVR_HD FDVR_INLINE float nominal_alpha(float stored) { return stored < 0.f ? -stored - 1.f : stored; }

// Fills `rgba` (one entry per table entry) with each entry's colour and its opacity for steps of length ds, each pair
// whose interpolated opacity could be off by more than kNominalAlphaError marked (see rgba_nominal).
void nominal_step_rgba(const struct TransferTable& t, float ds, Vec4* rgba);

struct TransferTable {
  float v0 = 0.f, v1 = 1.f;
  std::vector<Vec4> rgb_sigma;
  std::vector<uint8_t> blur;
  std::vector<uint8_t> material;  // dominant material index + 1; 0 = none
  TransferTableView view() const {
    TransferTableView v{rgb_sigma.data(), blur.data(), int(rgb_sigma.size()), v0, float(rgb_sigma.size() - 1) / (v1 - v0)};
    set_clear_range(v);
    return v;
  }
  // The entries around the first and the last with extinction bound the clear range (TransferTableView); a table
  // with none clears everything.
  void set_clear_range(TransferTableView& v) const {
    int first = -1, last = -1;
    for (int i = 0; i < int(rgb_sigma.size()); ++i)
      if (rgb_sigma[size_t(i)].w > 0.f) {
        if (first < 0) first = i;
        last = i;
      }
    v.clear_below = first < 0 ? 3.0e38f : float(first - 1);
    v.clear_above = first < 0 ? -1.f : float(last + 1);
  }
};

// Largest extinction stored: sigma * step beyond ~100 is opaque in float anyway; a finite cap keeps
// sigma * ds finite for every step and makes an opacity of exactly 1 representable.
constexpr float kMaxSigma = 1e30f;

// Bakes over [v0, v1] with `size` entries. Where materials overlap, opacities combine as independent
// absorbers (1 - prod(1 - a_i)), colours are opacity-weighted, and the blur level is the dominant material's.
TransferTable bake(const TransferFunction& tf, float v0, float v1, int size = 4096);

// Opacity of one material at value v (after window/level), for tests and the HUD.
float material_opacity(const TransferFunction& tf, const Material& m, float v);

}  // namespace fdvr
