// TOML -> Scene with full validation. The key names here are the documented, stable scene format (SCENE.md).
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "kernels/focal_plane.h"
#include "scene.h"
#include "toml_reader.h"

namespace fdvr {

namespace {

const std::vector<std::string> kDofModes = {"off", "stochastic", "random", "stochastic-no-reflection", "full-kernel",
                                            "stochastic-coherent", "prefiltered"};
const std::vector<std::string> kFbccModes = {"none", "gradient-red-blue", "discrete-red-blue", "discrete-yellow-cyan"};
const std::vector<std::string> kEdges = {"neutral", "dark", "light"};

void parse_volume(TomlReader r, Scene& s) {
  VolumeSpec& v = s.volume;
  v.source = r.string("source", v.source);
  if (v.source.empty()) r.fail("source", "must not be empty");
  if (v.source.rfind("phantom:", 0) != 0) {
    std::filesystem::path p(v.source);
    if (p.is_relative() && s.origin != "<built-in>" && !s.origin.empty()) {
      v.source_written = v.source;
      v.source = (std::filesystem::path(s.origin).parent_path() / p).lexically_normal().string();
    }
  }
  v.phantom_size = r.integer("phantom_size", v.phantom_size, 8, 1024);
  v.series_uid = r.string("series_uid", v.series_uid);
  v.mapping = r.choice("mapping", v.mapping, {"auto", "hu", "linear"});
  v.slope = r.number("slope", v.slope, -1e6, 1e6);
  if (v.slope == 0.0) r.fail("slope", "must not be 0");
  v.intercept = r.number("intercept", v.intercept, -1e9, 1e9);
  v.units = r.choice("units", v.units, {"HU", "raw"});
  r.finish();
}

Material parse_material(TomlReader r, int n_max_limit) {
  Material m;
  m.name = r.string("name", "");
  if (m.name.empty()) r.fail("name", "every material needs a name");
  m.color = r.vec3("color", m.color, 0.0, 1.0);
  for (const auto& row : r.rows("opacity", 2)) {
    if (row[1] < 0.0 || row[1] > 1.0) r.fail("opacity", "opacities must be in [0, 1]");
    if (!m.opacity.empty() && !(row[0] > m.opacity.back().value))
      r.fail("opacity", "control point values must increase strictly");
    m.opacity.push_back({float(row[0]), float(row[1])});
  }
  if (m.opacity.empty()) r.fail("opacity", "needs at least one [value, opacity] control point");
  m.blur = r.integer("blur", 1, 1, n_max_limit);
  r.finish();
  return m;
}

void parse_tf(TomlReader r, Scene& s) {
  s.tf_preset = r.string("preset", "");
  // A [tf] table that lists no materials adjusts the default preset (e.g. only a window/level shift or blurs).
  if (s.tf_preset.empty() && !r.has("material") && s.origin.rfind("preset ", 0) != 0) s.tf_preset = "ct-angiography";
  TransferFunction tf;
  if (!s.tf_preset.empty()) {
    toml::table pt = toml::parse(preset_text(s.tf_preset), "preset:" + s.tf_preset);
    Scene tmp;
    tmp.origin = "preset " + s.tf_preset;
    const toml::table* ptf = pt["tf"].as_table();
    if (!ptf) throw InputError("preset " + s.tf_preset + " has no [tf] table");
    parse_tf(TomlReader(*ptf, "tf", tmp.origin), tmp);
    tf = tmp.tf;
  }
  tf.units = r.choice("units", tf.units, {"HU", "raw"});
  tf.reference_step_mm = float(r.number("reference_step_mm", tf.reference_step_mm, 1e-3, 1e3));
  tf.level_shift = float(r.number("level_shift", tf.level_shift, -1e6, 1e6));
  tf.width_scale = float(r.number("width_scale", tf.width_scale, 1e-3, 1e3));
  tf.width_center = float(r.number("width_center", tf.width_center, -1e6, 1e6));
  if (const toml::array* mats = r.array("material")) {
    tf.materials.clear();  // a scene's own materials replace the preset's
    for (size_t i = 0; i < mats->size(); ++i) {
      const toml::table* mt = mats->get(i)->as_table();
      if (!mt) r.fail("material", "must be an array of tables ([[tf.material]])");
      tf.materials.push_back(parse_material(TomlReader(*mt, "tf.material[" + std::to_string(i) + "]", s.origin), kMaxKernel));
    }
  }
  // Per-material blur overrides by name, so a study case or --set can change one material's blur:
  //   [tf.blur] lumen = 8
  if (const toml::table* blur = r.table("blur")) {
    TomlReader br(*blur, "tf.blur", s.origin);
    for (auto& m : tf.materials) m.blur = br.integer(m.name, m.blur, 1, kMaxKernel);
    br.finish();
  }
  if (tf.materials.empty()) r.fail("material", "the transfer function has no materials (give tf.preset or [[tf.material]])");
  s.tf = tf;
  r.finish();
}

void parse_camera(TomlReader r, CameraSpec& c) {
  if (r.has("target")) c.target = r.vec3("target", {}, -1e6, 1e6);
  c.yaw_deg = float(r.number("yaw", c.yaw_deg, -36000, 36000));
  c.pitch_deg = float(r.number("pitch", c.pitch_deg, -89.9, 89.9));
  c.roll_deg = float(r.number("roll", c.roll_deg, -36000, 36000));
  if (r.has("distance")) c.distance_mm = float(r.number("distance", 0, 1e-3, 1e7));
  c.fov_deg = float(r.number("fov", c.fov_deg, 0.01, 179.0));
  r.finish();
}

void parse_clip(TomlReader r, Scene& s) {
  ClipSpec& c = s.clip;
  c.crop_min = r.vec3("crop_min", c.crop_min, 0.0, 1.0);
  c.crop_max = r.vec3("crop_max", c.crop_max, 0.0, 1.0);
  for (int a = 0; a < 3; ++a)
    if (!(c.crop_max[a] > c.crop_min[a])) r.fail("crop_max", "every element must exceed crop_min's");
  if (const toml::array* planes = r.array("plane")) {
    if (planes->size() > size_t(kMaxClipPlanes)) r.fail("plane", "at most " + std::to_string(kMaxClipPlanes) + " clip planes");
    for (size_t i = 0; i < planes->size(); ++i) {
      const toml::table* pt = planes->get(i)->as_table();
      if (!pt) r.fail("plane", "must be an array of tables ([[clip.plane]])");
      TomlReader pr(*pt, "clip.plane[" + std::to_string(i) + "]", s.origin);
      ClipSpec::Plane pl;
      pl.normal = pr.vec3("normal", {0, 0, 1}, -1e6, 1e6);
      if (!(length(pl.normal) > 0.f)) pr.fail("normal", "must not be the zero vector");
      pl.normal = normalize(pl.normal);
      pl.point = pr.vec3("point", {0, 0, 0}, -1e7, 1e7);
      pr.finish();
      c.planes.push_back(pl);
    }
  }
  r.finish();
}

void parse_lens(TomlReader r, LensSpec& l) {
  l.aperture_mm = float(r.number("aperture_mm", l.aperture_mm, 0.0, 1000.0));
  if (r.has("focal_length_mm")) l.focal_length_mm = float(r.number("focal_length_mm", 0, 1e-3, 1e7));
  if (r.has("magnification")) l.magnification = float(r.number("magnification", 0, 1e-4, 1e4));
  if (l.focal_length_mm && l.magnification)
    r.fail("magnification", "give either lens.focal_length_mm or lens.magnification, not both");
  if (r.has("focus_mm")) l.focus_mm = float(r.number("focus_mm", 0, 1e-3, 1e9));
  l.half_range_mm = float(r.number("half_range_mm", l.half_range_mm, 0.0, 1e7));
  l.blur_scale = float(r.number("blur_scale", l.blur_scale, 0.0, 100.0));
  l.n_max = r.integer("n_max", l.n_max, 1, kMaxKernel);
  l.tilt_x_deg = float(r.number("tilt_x_deg", l.tilt_x_deg, -kMaxTiltDeg, kMaxTiltDeg));
  l.tilt_y_deg = float(r.number("tilt_y_deg", l.tilt_y_deg, -kMaxTiltDeg, kMaxTiltDeg));
  r.finish();
}

void parse_effects(TomlReader r, EffectsSpec& e) {
  e.dof = r.choice("dof", e.dof, kDofModes);
  e.tfbb = r.boolean("tfbb", e.tfbb);
  std::string f = r.choice("fbcc", fbcc_name(e.fbcc), kFbccModes);
  for (size_t i = 0; i < kFbccModes.size(); ++i)
    if (kFbccModes[i] == f) e.fbcc = FbccMode(int(i));
  e.fbcc_strength = float(r.number("fbcc_strength", e.fbcc_strength, 1e-3, 5.0));
  std::string edge = r.choice("edge", edge_name(e.edge), kEdges);
  for (size_t i = 0; i < kEdges.size(); ++i)
    if (kEdges[i] == edge) e.edge = EdgeColor(int(i));
  e.shading = r.boolean("shading", e.shading);
  e.background = r.vec3("background", e.background, 0.0, 1.0);
  r.finish();
}

void parse_quality(TomlReader r, QualitySpec& q) {
  q.width = r.integer("width", q.width, 1, 16384);
  q.height = r.integer("height", q.height, 1, 16384);
  q.step_mm = float(r.number("step_mm", q.step_mm, 1e-4, 1e4));
  q.samples_per_ray = r.integer("samples_per_ray", q.samples_per_ray, 0, 1 << 20);
  q.early_termination = float(r.number("early_termination", q.early_termination, 0.01, 1.0));
  q.seed = uint32_t(r.integer("seed", int(q.seed), 0, 2147483647));
  q.frames = r.integer("frames", q.frames, 1, 1 << 16);
  q.jitter = r.boolean("jitter", q.jitter);
  if (r.has("empty_space_skipping")) {
    if (r.is_bool("empty_space_skipping"))
      q.empty_space_skipping = r.boolean("empty_space_skipping", true) ? SkipMode::On : SkipMode::Off;
    else if (r.is_string("empty_space_skipping") && r.string("empty_space_skipping", "") == "auto")
      q.empty_space_skipping = SkipMode::Auto;
    else
      r.fail("empty_space_skipping", "must be true, false or \"auto\"");
  }
  q.cpu_caster = r.choice("cpu_caster", q.cpu_caster, {"simd", "reference"});
  q.prefilter_stride = r.integer("prefilter_stride", q.prefilter_stride, 1, 16);
  if ((q.prefilter_stride & (q.prefilter_stride - 1)) != 0)
    r.fail("prefilter_stride", "must be 1, 2, 4, 8 or 16 (a stride is a power of two of grid steps)");
  r.finish();
}

}  // namespace

Scene parse_scene(const toml::table& table, const std::string& origin) {
  Scene s;
  s.origin = origin;
  TomlReader r(table, "", origin);
  if (const toml::table* t = r.table("volume")) parse_volume(TomlReader(*t, "volume", origin), s);
  if (const toml::table* t = r.table("tf")) parse_tf(TomlReader(*t, "tf", origin), s);
  else apply_preset(s, "ct-angiography");
  if (const toml::table* t = r.table("camera")) parse_camera(TomlReader(*t, "camera", origin), s.camera);
  if (const toml::table* t = r.table("clip")) parse_clip(TomlReader(*t, "clip", origin), s);
  if (const toml::table* t = r.table("lens")) parse_lens(TomlReader(*t, "lens", origin), s.lens);
  if (const toml::table* t = r.table("effects")) parse_effects(TomlReader(*t, "effects", origin), s.effects);
  if (const toml::table* t = r.table("quality")) parse_quality(TomlReader(*t, "quality", origin), s.quality);
  r.finish();
  for (const Material& m : s.tf.materials)
    if (m.blur > s.lens.n_max)
      throw InputError(origin + ": tf material \"" + m.name + "\" has blur " + std::to_string(m.blur) +
                       " above lens.n_max = " + std::to_string(s.lens.n_max));
  return s;
}

Scene parse_scene_text(const std::string& text, const std::string& origin) {
  toml::table t;
  try {
    t = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(m.str());
  }
  return parse_scene(t, origin);
}

std::string read_scene_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the scene file");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Scene load_scene_file(const std::string& path) { return parse_scene_text(read_scene_text(path), path); }

Scene default_scene() {
  Scene s;
  s.origin = "<built-in>";
  apply_preset(s, "ct-angiography");
  return s;
}

void apply_preset(Scene& s, const std::string& name) {
  Scene tmp = parse_scene_text(preset_text(name), "preset " + name);
  s.tf = tmp.tf;
  s.tf_preset = name;
}

std::string kernel_sampling_name(KernelSampling k) {
  static const char* n[] = {"off", "stochastic", "random", "stochastic-no-reflection", "full-kernel",
                            "stochastic-coherent", "prefiltered"};
  return n[int(k)];
}
std::string fbcc_name(FbccMode m) { return kFbccModes[size_t(m)]; }
std::string edge_name(EdgeColor e) { return kEdges[size_t(e)]; }

}  // namespace fdvr
