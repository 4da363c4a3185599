// The scene: one documented TOML file (see SCENE.md) that the CLI, the kiosk, the benchmarks and the study
// cases all use. Parsing validates every key: unknown keys and out-of-range values are InputErrors naming them.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "kernels/permutation.h"
#include "kernels/render_params.h"
#include "kernels/transfer_function.h"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace fdvr {

struct VolumeSpec {
  std::string source = "phantom:ct-angiography";  // "phantom:NAME" or a path (NIfTI file, DICOM folder)
  std::string source_written;  // the path as the scene wrote it, when `source` is it resolved (messages)
  int phantom_size = 192;                          // phantoms: voxels along each axis
  std::string series_uid;
  std::string mapping = "auto";  // auto | hu | linear (see platform/io/volume_io.h)
  double slope = 1.0, intercept = 0.0;
  std::string units = "raw";     // units of a "linear" mapping's result
};

struct CameraSpec {
  std::optional<Vec3> target;    // patient mm; default: the volume's centre
  float yaw_deg = 0.f, pitch_deg = 0.f, roll_deg = 0.f;
  std::optional<float> distance_mm;  // default: the volume fits the view
  float fov_deg = 30.f;          // horizontal field of view
};

struct ClipSpec {
  Vec3 crop_min{0, 0, 0}, crop_max{1, 1, 1};  // fractions of the volume's extent along i, j, k
  struct Plane {
    Vec3 normal, point;  // patient mm; the side the normal points to is kept
  };
  std::vector<Plane> planes;
};

struct LensSpec {
  float aperture_mm = 0.f;
  std::optional<float> focal_length_mm;  // give this or magnification; default magnification 2 (thesis)
  std::optional<float> magnification;
  std::optional<float> focus_mm;         // default: the camera's distance to the target
  float half_range_mm = 0.f;
  float blur_scale = 1.f;
  int n_max = 30;
  float tilt_x_deg = 0.f;                // plane of focus tilted about the image's horizontal axis (focal_plane.h)
  float tilt_y_deg = 0.f;                // ... and about its vertical axis; each within +-kMaxTiltDeg
};

enum class EdgeColor { Neutral, Dark, Light };

struct EffectsSpec {
  std::string dof = "off";  // off | stochastic | random | stochastic-no-reflection | full-kernel | stochastic-coherent | prefiltered
  bool tfbb = false;
  FbccMode fbcc = FbccMode::None;
  float fbcc_strength = 1.f;
  EdgeColor edge = EdgeColor::Neutral;
  bool shading = false;
  Vec3 background{0, 0, 0};
};

// quality.empty_space_skipping: true, false or "auto". Skipping never changes a deterministic image, only its
// time, and which way is faster depends on the scene and the image size (a dense scan drawn small loses time to the
// brick look-ups). "auto" lets a tool that renders many frames time both ways and keep the faster
// (app/kiosk/skip_choice.h); a one-shot render takes it as true.
enum class SkipMode { Off, On, Auto };

struct QualitySpec {
  int width = 512, height = 512;
  float step_mm = 0.5f;
  int samples_per_ray = 0;  // > 0: the step is the volume diagonal / samples_per_ray (the thesis's setting)
  float early_termination = 0.99f;
  uint32_t seed = 1;
  int frames = 1;           // progressive frames averaged for a still image
  bool jitter = true;
  SkipMode empty_space_skipping = SkipMode::Auto;  // jump over bricks the TF makes fully transparent (image unchanged)
  std::string cpu_caster = "simd";   // CPU full focus: "simd" (packet caster) or "reference" (per-pixel caster)
  int prefilter_stride = 16;         // prefiltered DoF: most grid steps one blurred read stands for (1, 2, 4, 8, 16)
};

struct Scene {
  std::string origin;  // file the scene came from (for relative paths and messages), or "<built-in>"
  VolumeSpec volume;
  std::string tf_preset;  // name of the preset the TF came from, if any
  TransferFunction tf;
  CameraSpec camera;
  ClipSpec clip;
  LensSpec lens;
  EffectsSpec effects;
  QualitySpec quality;
};

// Parses a scene from a TOML table; `origin` names it in messages and anchors relative volume paths.
Scene parse_scene(const toml::table& table, const std::string& origin);
Scene load_scene_file(const std::string& path);
// The text of a scene file; InputError naming the file when it cannot be read.
std::string read_scene_text(const std::string& path);
Scene parse_scene_text(const std::string& text, const std::string& origin);
// The built-in default: the CT-angiography phantom with the angiography preset.
Scene default_scene();

// Applies "dotted.key=value" overrides (values in TOML syntax; bare words are strings) to the TOML text of a
// scene and parses the result, so overrides get exactly the same validation as the file.
std::string apply_overrides(const std::string& scene_text, const std::vector<std::string>& overrides);

// Built-in TF presets (config/presets/*.toml, embedded at build time).
std::vector<std::string> preset_names();
// The preset's TOML text ([tf] table); throws InputError listing the known names.
std::string preset_text(const std::string& name);
// Replaces the scene's TF by the named preset.
void apply_preset(Scene& scene, const std::string& name);

std::string kernel_sampling_name(KernelSampling k);
std::string fbcc_name(FbccMode m);
std::string edge_name(EdgeColor e);

}  // namespace fdvr
