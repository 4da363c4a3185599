#include "study_scene_toml.h"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace fdvr {

namespace {

// Floats as the shortest decimal that reads back to the same float (no 0.9200000166893005 noise).
double tidy(float f) {
  char buf[32];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, double(f));
    if (std::strtof(buf, nullptr) == f) break;
  }
  return std::strtod(buf, nullptr);
}

toml::array vec(const Vec3& v) { return toml::array{tidy(v.x), tidy(v.y), tidy(v.z)}; }

}  // namespace

std::string scene_to_toml(const Scene& s, const std::string& relative_to_dir, bool with_image_size) {
  toml::table root;

  toml::table volume;
  std::string source = s.volume.source;
  if (!relative_to_dir.empty() && source.rfind("phantom:", 0) != 0) {
    std::error_code ec;
    std::filesystem::path rel = std::filesystem::relative(source, relative_to_dir, ec);
    if (!ec && !rel.empty()) source = rel.string();
  }
  volume.insert("source", source);
  volume.insert("phantom_size", s.volume.phantom_size);
  if (!s.volume.series_uid.empty()) volume.insert("series_uid", s.volume.series_uid);
  volume.insert("mapping", s.volume.mapping);
  if (s.volume.mapping == "linear") {
    volume.insert("slope", s.volume.slope);
    volume.insert("intercept", s.volume.intercept);
    volume.insert("units", s.volume.units);
  }
  root.insert("volume", volume);

  toml::table tf;
  if (!s.tf_preset.empty()) tf.insert("preset", s.tf_preset);  // for the name only: the materials follow in full
  tf.insert("units", s.tf.units);
  tf.insert("reference_step_mm", tidy(s.tf.reference_step_mm));
  tf.insert("level_shift", tidy(s.tf.level_shift));
  tf.insert("width_scale", tidy(s.tf.width_scale));
  tf.insert("width_center", tidy(s.tf.width_center));
  toml::array materials;
  for (const Material& m : s.tf.materials) {
    toml::table mt;
    mt.insert("name", m.name);
    mt.insert("color", vec(m.color));
    toml::array points;
    for (const ControlPoint& p : m.opacity) points.push_back(toml::array{tidy(p.value), tidy(p.opacity)});
    mt.insert("opacity", points);
    mt.insert("blur", m.blur);
    materials.push_back(mt);
  }
  tf.insert("material", materials);
  root.insert("tf", tf);

  toml::table camera;
  if (s.camera.target) camera.insert("target", vec(*s.camera.target));
  camera.insert("yaw", tidy(s.camera.yaw_deg));
  camera.insert("pitch", tidy(s.camera.pitch_deg));
  camera.insert("roll", tidy(s.camera.roll_deg));
  if (s.camera.distance_mm) camera.insert("distance", tidy(*s.camera.distance_mm));
  camera.insert("fov", tidy(s.camera.fov_deg));
  root.insert("camera", camera);

  toml::table clip;
  clip.insert("crop_min", vec(s.clip.crop_min));
  clip.insert("crop_max", vec(s.clip.crop_max));
  if (!s.clip.planes.empty()) {
    toml::array planes;
    for (const ClipSpec::Plane& p : s.clip.planes) planes.push_back(toml::table{{"normal", vec(p.normal)}, {"point", vec(p.point)}});
    clip.insert("plane", planes);
  }
  root.insert("clip", clip);

  toml::table lens;
  lens.insert("aperture_mm", tidy(s.lens.aperture_mm));
  if (s.lens.focal_length_mm) lens.insert("focal_length_mm", tidy(*s.lens.focal_length_mm));
  if (s.lens.magnification) lens.insert("magnification", tidy(*s.lens.magnification));
  if (s.lens.focus_mm) lens.insert("focus_mm", tidy(*s.lens.focus_mm));
  lens.insert("half_range_mm", tidy(s.lens.half_range_mm));
  lens.insert("blur_scale", tidy(s.lens.blur_scale));
  lens.insert("n_max", s.lens.n_max);
  if (s.lens.tilt_x_deg != 0.f) lens.insert("tilt_x_deg", tidy(s.lens.tilt_x_deg));
  if (s.lens.tilt_y_deg != 0.f) lens.insert("tilt_y_deg", tidy(s.lens.tilt_y_deg));
  root.insert("lens", lens);

  toml::table effects;
  effects.insert("dof", s.effects.dof);
  effects.insert("tfbb", s.effects.tfbb);
  effects.insert("fbcc", fbcc_name(s.effects.fbcc));
  effects.insert("fbcc_strength", tidy(s.effects.fbcc_strength));
  effects.insert("edge", edge_name(s.effects.edge));
  effects.insert("shading", s.effects.shading);
  effects.insert("background", vec(s.effects.background));
  root.insert("effects", effects);

  toml::table quality;
  if (with_image_size) {
    quality.insert("width", s.quality.width);
    quality.insert("height", s.quality.height);
  }
  quality.insert("step_mm", tidy(s.quality.step_mm));
  quality.insert("samples_per_ray", s.quality.samples_per_ray);
  quality.insert("early_termination", tidy(s.quality.early_termination));
  quality.insert("seed", std::int64_t(s.quality.seed));
  quality.insert("frames", s.quality.frames);
  quality.insert("jitter", s.quality.jitter);
  if (s.quality.empty_space_skipping == SkipMode::Auto) quality.insert("empty_space_skipping", "auto");
  else quality.insert("empty_space_skipping", s.quality.empty_space_skipping == SkipMode::On);
  quality.insert("cpu_caster", s.quality.cpu_caster);
  quality.insert("prefilter_stride", s.quality.prefilter_stride);
  root.insert("quality", quality);

  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

std::string method_code_of(const Scene& s) {
  bool blurred = false;
  for (const Material& m : s.tf.materials) blurred = blurred || m.blur > 1;
  const bool tfbb = s.effects.tfbb && blurred;
  const bool dof = s.effects.dof != "off" && s.lens.aperture_mm > 0.f;
  std::string code = tfbb && dof ? "TFBB+DoF" : tfbb ? "TFBB" : dof ? "DoF" : "FF";
  switch (s.effects.fbcc) {
    case FbccMode::None: return code + "/NCC";
    case FbccMode::GradientRedBlue: return code + "/RFBO+";
    case FbccMode::DiscreteRedBlue: return code + "/RFBO";
    case FbccMode::DiscreteYellowCyan: return code + "/YFCO";
  }
  return code + "/NCC";
}

}  // namespace fdvr
