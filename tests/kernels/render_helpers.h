// Small scenes for renderer tests, built through the same scene path the tools use.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "kernels/renderer.h"

namespace fdvr::test {

struct Rendered {
  Image image;
  RenderStats stats;
  RenderParams params;
};

// Renders `scene_text` (TOML, scene format) with `overrides` on the given backend; `adjust`, where given, changes
// the built parameters first (what no scene key sets).
inline Rendered render_scene(const std::string& scene_text, const std::vector<std::string>& overrides = {},
                             Backend backend = Backend::Cpu, int frames = 1,
                             const std::function<void(RenderParams&)>& adjust = {}) {
  Scene s = parse_scene_text(apply_overrides(scene_text, overrides), "test-scene");
  Volume v = load_scene_volume(s);
  Rendered r;
  r.params = build_render_params(s, v);
  if (adjust) adjust(r.params);
  TransferTable t = build_transfer_table(s, v);
  auto renderer = make_renderer(backend);
  renderer->set_volume(v);
  renderer->set_transfer(t);
  for (int k = 0; k < frames; ++k) {
    r.params.frame = uint32_t(k);
    renderer->render(r.params, k > 0, k == 0 ? &r.stats : nullptr);
  }
  renderer->read_image(r.image);
  return r;
}

inline double rmse(const Image& a, const Image& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const Vec4 &p = a.pixels[i], &q = b.pixels[i];
    s += (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z);
  }
  return std::sqrt(s / (3.0 * double(a.pixels.size())));
}

inline bool all_finite(const Image& a) {
  for (const Vec4& p : a.pixels)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w)) return false;
  return true;
}

inline bool bit_identical(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return false;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const Vec4 &p = a.pixels[i], &q = b.pixels[i];
    if (p.x != q.x || p.y != q.y || p.z != q.z || p.w != q.w) return false;
  }
  return true;
}

// The angiography phantom, small, seen from the front, with a lens whose focus lies in the volume.
inline const char* kSmallAngio = R"(
[volume]
source = "phantom:ct-angiography"
phantom_size = 64
[tf]
preset = "ct-angiography"
[camera]
yaw = 20
pitch = 10
[lens]
aperture_mm = 40
focus_mm = 650
[quality]
width = 64
height = 64
step_mm = 1.0
)";

}  // namespace fdvr::test

namespace fdvr::test {

// Renders a volume built by the test, with the rest of the scene from TOML.
inline Rendered render_volume(const Volume& v, const std::string& scene_text,
                              const std::vector<std::string>& overrides = {}, Backend backend = Backend::Cpu) {
  Scene s = parse_scene_text(apply_overrides(scene_text, overrides), "test-scene");
  Rendered r;
  r.params = build_render_params(s, v);
  TransferTable t = build_transfer_table(s, v);
  auto renderer = make_renderer(backend);
  renderer->set_volume(v);
  renderer->set_transfer(t);
  for (int k = 0; k < s.quality.frames; ++k) {
    r.params.frame = uint32_t(k);
    renderer->render(r.params, k > 0, k == 0 ? &r.stats : nullptr);
  }
  renderer->read_image(r.image);
  return r;
}

// Two textured blocks at known depths seen from the front (camera at -y): "near" (values -1 +- 0.4, patient
// x < -10 mm, y in [-50, -30]) and "far" (values 2 +- 0.4, x > 10 mm, y in [30, 50]); background 0 belongs to no
// material, and the values are chosen so partial-volume edges of one block never pass through the other's range.
inline Volume two_blocks() {
  Volume v;
  v.dims = {64, 64, 48};
  v.units = "raw";
  v.source = "two-blocks";
  v.index_to_patient.A = Mat3{{{2, 0, 0}, {0, 2, 0}, {0, 0, 2}}};
  v.index_to_patient.t = {-63, -63, -47};
  v.voxels.assign(v.voxel_count(), 0.f);
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        Vec3 p = v.index_to_patient.point({float(i), float(j), float(k)});
        if (std::fabs(p.z) > 30.f) continue;
        // A texture inside each block, so blurring its interior changes the image.
        float texture = 0.4f * std::sin(p.x * 0.8f) * std::cos(p.z * 0.6f);
        if (p.x > -56 && p.x < -10 && p.y > -50 && p.y < -30) v.voxels[v.index(i, j, k)] = -1.f + texture;
        if (p.x > 10 && p.x < 56 && p.y > 30 && p.y < 50) v.voxels[v.index(i, j, k)] = 2.f + texture;
      }
  return v;
}

inline const char* kTwoBlocksScene = R"(
[tf]
units = "raw"
[[tf.material]]
name = "near"
color = [0.2, 0.9, 0.3]
opacity = [[-1.5, 0.5], [-0.5, 0.02]]
[[tf.material]]
name = "far"
color = [0.9, 0.3, 0.2]
opacity = [[1.5, 0.02], [2.5, 0.5]]
[camera]
distance = 250
fov = 30
[lens]
aperture_mm = 30
focus_mm = 250
[quality]
width = 72
height = 48
step_mm = 1.0
)";

}  // namespace fdvr::test
