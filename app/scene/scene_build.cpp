#include "scene_build.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "kernels/focal_plane.h"
#include "phantoms.h"
#include "platform/error.h"
#include "platform/io/volume_io.h"

namespace fdvr {

namespace {

constexpr float kDegToRad = 3.14159265358979f / 180.f;

Vec3 volume_centre(const Volume& v) {
  return v.index_to_patient.point({0.5f * float(v.dims.x - 1), 0.5f * float(v.dims.y - 1), 0.5f * float(v.dims.z - 1)});
}

// Corners of the cell-centred volume box [-0.5, dims - 0.5] in patient space.
void volume_corners(const Volume& v, Vec3 out[8]) {
  for (int c = 0; c < 8; ++c) {
    Vec3 idx{c & 1 ? float(v.dims.x) - 0.5f : -0.5f, c & 2 ? float(v.dims.y) - 0.5f : -0.5f,
             c & 4 ? float(v.dims.z) - 0.5f : -0.5f};
    out[c] = v.index_to_patient.point(idx);
  }
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

Volume load_scene_volume(const Scene& scene, bool read_patient_identity) {
  const VolumeSpec& vs = scene.volume;
  if (vs.source.rfind("phantom:", 0) == 0) return make_phantom(vs.source.substr(8), vs.phantom_size);
  LoadOptions o;
  o.series_uid = vs.series_uid;
  o.mapping = vs.mapping;
  o.raw_slope = vs.slope;
  o.raw_intercept = vs.intercept;
  o.units = vs.units;
  o.read_patient_identity = read_patient_identity;
  std::error_code ec;
  if (!vs.source.empty() && !std::filesystem::exists(vs.source, ec)) {
    // Name both: what the scene wrote and where that led (relative paths are relative to the scene file).
    std::string where = std::filesystem::absolute(vs.source, ec).lexically_normal().string();
    if (where.empty()) where = vs.source;
    throw InputError(scene.origin + ": volume.source " +
                     (vs.source_written.empty() ? "\"" + vs.source + "\"" :
                                                  "\"" + vs.source_written + "\" (relative to the scene file)") +
                     ": no such file or folder at " + where);
  }
  return load_volume(vs.source, o);
}

Camera build_camera(const CameraSpec& spec, const Volume& v, int width, int height, float* distance_out) {
  Vec3 target = spec.target ? *spec.target : volume_centre(v);
  Vec3 corners[8];
  volume_corners(v, corners);
  float radius = 0.f;
  for (const Vec3& c : corners) radius = std::max(radius, length(c - volume_centre(v)));
  const float fov_x = spec.fov_deg * kDegToRad;
  const float tan_x = std::tan(0.5f * fov_x), tan_y = tan_x * float(height) / float(width);
  const float half_min = std::atan(std::min(tan_x, tan_y));
  float distance = spec.distance_mm ? *spec.distance_mm : 1.05f * radius / std::sin(half_min);
  // Orbit: yaw about the patient's head axis (z), pitch towards the head; yaw = pitch = 0 looks from anterior.
  const float yaw = spec.yaw_deg * kDegToRad, pitch = spec.pitch_deg * kDegToRad, roll = spec.roll_deg * kDegToRad;
  Vec3 offset{-std::sin(yaw) * std::cos(pitch), -std::cos(yaw) * std::cos(pitch), std::sin(pitch)};
  Camera c;
  c.position = target + offset * distance;
  c.forward = normalize(-offset);
  Vec3 right = normalize(cross(c.forward, Vec3{0, 0, 1}));
  Vec3 up = cross(right, c.forward);
  c.right = right * std::cos(roll) + up * std::sin(roll);
  c.up = up * std::cos(roll) - right * std::sin(roll);
  c.width = width;
  c.height = height;
  c.pixel_pitch = 2.f * tan_x / float(width);
  if (distance_out) *distance_out = distance;
  return c;
}

float focal_length_mm(const LensSpec& lens, float focus_mm) {
  if (lens.focal_length_mm) return *lens.focal_length_mm;
  float m = lens.magnification ? *lens.magnification : 2.f;  // the thesis's default magnification
  return m * focus_mm / (1.f + m);
}

RenderParams build_render_params(const Scene& s, const Volume& v) {
  if (v.dims.x < 1 || v.dims.y < 1 || v.dims.z < 1) throw InputError(v.source + ": the volume is empty");
  RenderParams p;
  float distance = 0.f;
  p.camera = build_camera(s.camera, v, s.quality.width, s.quality.height, &distance);
  p.dims = v.dims;
  if (!invert(v.index_to_patient, p.patient_to_index))
    throw InputError(v.source + ": the voxel grid is degenerate (singular index-to-patient matrix)");
  for (int a = 0; a < 3; ++a) {
    p.crop_lo[a] = s.clip.crop_min[a] * float(v.dims[a]) - 0.5f;
    p.crop_hi[a] = s.clip.crop_max[a] * float(v.dims[a]) - 0.5f;
  }
  // Clip planes move to index space: n.(A x + t) >= n.q  <=>  (A^T n).x >= n.q - n.t.
  const Mat3& A = v.index_to_patient.A;
  for (const auto& pl : s.clip.planes) {
    ClipPlane& cp = p.clip_planes[p.clip_plane_count++];
    cp.normal = {A.m[0][0] * pl.normal.x + A.m[1][0] * pl.normal.y + A.m[2][0] * pl.normal.z,
                 A.m[0][1] * pl.normal.x + A.m[1][1] * pl.normal.y + A.m[2][1] * pl.normal.z,
                 A.m[0][2] * pl.normal.x + A.m[1][2] * pl.normal.y + A.m[2][2] * pl.normal.z};
    cp.offset = dot(pl.normal, pl.point) - dot(pl.normal, v.index_to_patient.t);
  }

  const LensSpec& ls = s.lens;
  p.lens.aperture_mm = ls.aperture_mm;
  p.lens.focus_mm = ls.focus_mm ? *ls.focus_mm : distance;
  p.lens.half_range_mm = ls.half_range_mm;
  p.lens.blur_scale = ls.blur_scale;
  p.lens.n_max = ls.n_max;
  p.lens.pixel_pitch = p.camera.pixel_pitch;
  set_focal_plane_tilt(p.lens, ls.tilt_x_deg, ls.tilt_y_deg);
  const float f = focal_length_mm(ls, p.lens.focus_mm);
  if (!(p.lens.focus_mm > f))
    throw InputError(s.origin + ": lens.focus_mm = " + num(p.lens.focus_mm) + " does not exceed the focal length " +
                     num(f) + " mm: a thin lens forms no real image of the focus plane (need L > f)");

  const EffectsSpec& e = s.effects;
  p.dof = e.dof != "off";
  p.sampling = e.dof == "random"                     ? KernelSampling::Random
               : e.dof == "stochastic-no-reflection" ? KernelSampling::StochasticNoReflection
               : e.dof == "full-kernel"              ? KernelSampling::FullKernel
               : e.dof == "stochastic-coherent"      ? KernelSampling::StochasticCoherent
               : e.dof == "prefiltered"              ? KernelSampling::Prefiltered
                                                     : KernelSampling::Stochastic;  // also TFBB's method with dof = off
  p.tfbb = e.tfbb;
  for (const Material& m : s.tf.materials) p.tfbb_max_blur = std::max(p.tfbb_max_blur, std::min(m.blur, ls.n_max));
  p.fbcc = FbccCoder::make(e.fbcc, p.lens.n_max, e.fbcc_strength);
  float edge = e.edge == EdgeColor::Dark ? 0.f : (e.edge == EdgeColor::Light ? 1.f : 0.5f);
  p.empty_rgba = {edge, edge, edge, 0.f};  // alpha 0 always: a visible empty space would be fog
  p.background = {e.background.x, e.background.y, e.background.z, 1.f};
  p.shading = e.shading;

  Vec3 corners[8];
  volume_corners(v, corners);
  float diag = 0.f, near_depth = 3e38f, far_depth = 0.f;
  for (int i = 0; i < 8; ++i) {
    float depth = dot(corners[i] - p.camera.position, p.camera.forward);
    near_depth = std::min(near_depth, depth);
    far_depth = std::max(far_depth, depth);
    for (int j = i + 1; j < 8; ++j) diag = std::max(diag, length(corners[i] - corners[j]));
  }
  p.step_mm = s.quality.samples_per_ray > 0 ? diag / float(s.quality.samples_per_ray) : s.quality.step_mm;
  if (!(p.step_mm > 0.f)) p.step_mm = 1.f;
  p.early_termination = s.quality.early_termination;
  p.seed = s.quality.seed;
  p.jitter = s.quality.jitter;
  // No ray needs more steps than the volume's diagonal (plus the blur margin) holds; the bound only guards
  // against a runaway loop.
  p.max_steps = int(std::min(1.0e8, 4.0 * double(diag) / double(p.step_mm) + 16.0));

  // Design section 4: rays within half the largest kernel diagonal of the volume's footprint must still be
  // cast, or blurred edges are cut. The largest DoF kernel that really occurs is at the volume's nearest or
  // farthest depth (the CoC grows monotonically away from the focus band), so the margin uses that, not n_max.
  const Vec3 sp = v.spacing();
  const float min_spacing = std::max(1e-6f, std::min(sp.x, std::min(sp.y, sp.z)));
  auto reach_index = [&](int n) {
    const float reach_px = float(n) * 1.41421356f * 0.5f + 1.f;
    return reach_px * p.camera.pixel_pitch * std::max(far_depth, 1.f) / min_spacing;
  };
  const bool dof_active = p.dof && p.lens.aperture_mm > 0.f;
  int n_dof = dof_active ? std::max(dof_blur_level(p.lens, near_depth), dof_blur_level(p.lens, far_depth)) : 1;
  if (dof_active && lens_is_tilted(p.lens)) {
    // Tilted plane of focus: the CoC is |affine| / depth over the volume (focal_plane.h), whose largest value on
    // a box is at a corner, each seen along its own ray (its own depth scale k).
    n_dof = 1;
    for (const Vec3& c : corners) {
      const Vec3 d = c - p.camera.position;
      const float z = dot(d, p.camera.forward);
      const float k = z > 0.f ? 1.f - dot(d, p.camera.right) / z * p.lens.tilt_slope_y -
                                    dot(d, p.camera.up) / z * p.lens.tilt_slope_x
                              : 1.f;
      n_dof = std::max(n_dof, dof_blur_level(p.lens, z, k));
    }
  }
  const int n_tfbb = p.tfbb ? p.tfbb_max_blur : 1;
  p.dof_max_blur = n_dof;
  if (dof_active) {
    p.blur_margin_index = reach_index(std::max(n_dof, n_tfbb));
    p.max_steps = int(std::min(1.0e8, double(p.max_steps) + 4.0 * double(p.blur_margin_index * min_spacing) / double(p.step_mm)));
  }
  if (std::max(n_dof, n_tfbb) > 1) p.blur_reach_index = reach_index(std::max(n_dof, n_tfbb));
  p.empty_space_skipping = s.quality.empty_space_skipping != SkipMode::Off;  // "auto": on, unless a tool times it
  p.cpu_reference_path = s.quality.cpu_caster == "reference";
  p.prefilter_max_stride = s.quality.prefilter_stride;
  return p;
}

TransferTable build_transfer_table(const Scene& s, const Volume& v) {
  if (s.tf.units == "HU" && v.units != "HU") {
    // Why the values are not HU depends on where they came from; say it for the source actually given.
    std::string why;
    if (v.format == "NIfTI") why = "NIfTI has no intensity unit";
    else if (v.format == "DICOM")
      why = "a DICOM " + (v.modality.empty() ? std::string("series") : v.modality + " series") +
            " whose RescaleSlope/Intercept give no Hounsfield units; only CT values are HU";
    else if (v.format == "phantom") why = "this phantom's values have no physical unit";
    else why = "its values have no known unit";
    throw InputError(v.source + ": the transfer function" + (s.tf_preset.empty() ? "" : " (preset " + s.tf_preset + ")") +
                     " is written in HU, but this volume's values are \"" + v.units + "\" (" + why +
                     "). State the mapping: volume.mapping = \"linear\" with "
                     "volume.slope/intercept and volume.units = \"HU\", or volume.mapping = \"hu\" if the stored "
                     "values already are HU, or write the TF in raw units (tf.units = \"raw\").");
  }
  float lo, hi;
  value_range(v, lo, hi);
  // Cover the TF's own control points too, so window/level shifts never run off the table.
  for (const Material& m : s.tf.materials)
    for (const ControlPoint& c : m.opacity) {
      lo = std::min(lo, c.value - std::fabs(s.tf.level_shift));
      hi = std::max(hi, c.value + std::fabs(s.tf.level_shift));
    }
  return bake(s.tf, lo, hi, 4096);
}

}  // namespace fdvr
