#include <gtest/gtest.h>

#include <cmath>

#include "app/kiosk/adaptive_quality.h"
#include "app/kiosk/focus_tools.h"
#include "app/kiosk/keyboard_mouse.h"
#include "app/kiosk/platform_report.h"
#include "app/kiosk/view_state.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"

namespace fdvr {
namespace {

// A synthetic machine: frame time = full_ms * s^2 / k.
double frame_time(double full_ms, const QualityLevel& q) { return full_ms * q.scale * q.scale / q.step_factor; }

TEST(AdaptiveQuality, HoldsTheTargetOnASlowMachine) {
  AdaptiveQuality aq(33, 0.25f, 4);
  QualityLevel q = aq.level();
  for (int i = 0; i < 20; ++i) q = aq.update(q, frame_time(200, q));
  EXPECT_LE(frame_time(200, q), 33 * 1.001);
  EXPECT_GE(frame_time(200, q), 33 * 0.8);  // and does not waste quality (scale quantized to 1/32)
  EXPECT_EQ(q.step_factor, 1.f);  // resolution is given up first
}

TEST(AdaptiveQuality, FullQualityWhenTheMachineIsFast) {
  AdaptiveQuality aq(33, 0.25f, 4);
  QualityLevel q = aq.level();
  for (int i = 0; i < 20; ++i) q = aq.update(q, frame_time(10, q));
  EXPECT_EQ(q.scale, 1.f);
  EXPECT_EQ(q.step_factor, 1.f);
}

TEST(AdaptiveQuality, StepGrowsOnlyAtTheSmallestScaleAndIsBounded) {
  AdaptiveQuality aq(10, 0.25f, 4);
  QualityLevel q = aq.level();
  for (int i = 0; i < 30; ++i) q = aq.update(q, frame_time(1000, q));
  EXPECT_EQ(q.scale, 0.25f);
  EXPECT_EQ(q.step_factor, 4.f);
  EXPECT_EQ(aq.update(q, std::nan("")).scale, q.scale);  // a bogus measurement changes nothing
}

TEST(FocusSweep, OscillatesThroughTheBandAtTheRate) {
  FocusSweep s;
  s.start(500, 40, 0.5, 0);
  const std::int64_t sec = 1000000000;
  EXPECT_NEAR(s.focus_at(0), 500, 1e-9);
  EXPECT_NEAR(s.focus_at(sec / 2), 520, 1e-9);  // quarter period at 0.5 Hz
  EXPECT_NEAR(s.focus_at(3 * sec / 2), 480, 1e-9);
  EXPECT_NEAR(s.focus_at(2 * sec), 500, 1e-6);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 1000; ++i) lo = std::min(lo, s.focus_at(i * sec / 100)), hi = std::max(hi, s.focus_at(i * sec / 100));
  EXPECT_NEAR(hi - lo, 40, 1e-3);
}

TEST(PickToFocus, FindsTheSurfaceDepthOfAnOpaqueSlab) {
  // A volume that is empty except for an opaque slab between two known depths.
  Scene scene = default_scene();
  scene.volume.phantom_size = 32;
  scene.quality.width = 64;
  scene.quality.height = 48;
  Volume v = load_scene_volume(scene);
  float lo, hi;
  value_range(v, lo, hi);
  std::fill(v.voxels.begin(), v.voxels.end(), lo);
  RenderParams p = build_render_params(scene, v);
  // Fill the voxels beyond depth d0 along the view axis with the highest value (opaque in the preset).
  const DepthRange dr = volume_depth_range(p.camera, v);
  const float d0 = 0.5f * (dr.near_mm + dr.far_mm);
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        Vec3 x = v.index_to_patient.point({float(i), float(j), float(k)});
        if (dot(x - p.camera.position, p.camera.forward) > d0) v.voxels[v.index(i, j, k)] = hi;
      }
  TransferTable t = build_transfer_table(scene, v);
  const float d = pick_focus_depth(p, v, t, 32, 24);
  ASSERT_GT(d, 0);
  const float voxel = v.spacing().x;
  EXPECT_NEAR(d, d0, 1.5f * voxel + p.step_mm);
  EXPECT_LT(pick_focus_depth(p, v, t, -5, 3), 0);                      // outside the image: nothing
}

// preset.next on a volume without HU (the soak's raw-unit sphere) must never reach an HU preset: the TF builder
// refuses that, which ended the kiosk. Every preset the view offers builds; on an HU volume all are offered.
TEST(KioskView, OffersOnlyPresetsTheVolumeCanTake) {
  Scene raw = parse_scene_text(
      "[volume]\nsource = \"phantom:sphere\"\nphantom_size = 16\n[tf]\nunits = \"raw\"\n[[tf.material]]\n"
      "name = \"ball\"\ncolor = [0.9, 0.8, 0.6]\nopacity = [[0.2, 0.0], [1.0, 0.1]]\n",
      "raw.toml");
  Volume rv = load_scene_volume(raw);
  ASSERT_NE(rv.units, "HU");
  KioskView raw_view(raw, rv, 32, 24);
  ControlRegistry c;
  raw_view.configure(c);
  const ControlSpec* p = c.find("preset.index");
  ASSERT_NE(p, nullptr);
  for (int i = int(p->min); i <= int(p->max); ++i) {
    Scene s = raw;
    s.tf = raw_view.transfer_function(i);
    EXPECT_NO_THROW(build_transfer_table(s, rv)) << "preset " << i;
  }
  EXPECT_EQ(p->max, -1) << "every shipped preset is in HU";

  Scene hu = default_scene();
  hu.volume.phantom_size = 16;
  Volume hv = load_scene_volume(hu);
  KioskView hu_view(hu, hv, 32, 24);
  ControlRegistry c2;
  hu_view.configure(c2);
  EXPECT_EQ(c2.find("preset.index")->max, double(preset_names().size()) - 1);
}

// A scene that starts from a preset and adjusts it (window/level, a material's blur) is shown as written: the
// kiosk's preset control starts on the scene's preset, and that must not reload the bare preset (it did: the
// AVM CTA's level_shift = -60 was lost, and thin vessels vanished from the kiosk's image).
TEST(KioskView, TheScenesOwnPresetKeepsItsWindowAndBlur) {
  Scene scene = parse_scene_text(
      "[volume]\nsource = \"phantom:ct-angiography\"\nphantom_size = 16\n[tf]\npreset = \"ct-angiography\"\n"
      "level_shift = -60\nwidth_scale = 1.5\nwidth_center = 300\n[tf.blur]\nbone = 3\n",
      "shifted.toml");
  Volume v = load_scene_volume(scene);
  KioskView view(scene, v, 32, 24);
  ControlRegistry c;
  view.configure(c);
  ASSERT_GE(c.value("preset.index"), 0) << "the preset control starts on the scene's preset";
  const Scene shown = view.scene_for(c, 32, 24);
  EXPECT_EQ(shown.tf.level_shift, -60.f);
  EXPECT_EQ(shown.tf.width_scale, 1.5f);
  EXPECT_EQ(shown.tf.width_center, 300.f);
  ASSERT_EQ(shown.tf.materials.size(), scene.tf.materials.size());
  for (size_t i = 0; i < scene.tf.materials.size(); ++i) {
    EXPECT_EQ(shown.tf.materials[i].blur, scene.tf.materials[i].blur) << scene.tf.materials[i].name;
    ASSERT_EQ(shown.tf.materials[i].opacity.size(), scene.tf.materials[i].opacity.size());
    for (size_t k = 0; k < scene.tf.materials[i].opacity.size(); ++k)
      EXPECT_EQ(shown.tf.materials[i].opacity[k].value, scene.tf.materials[i].opacity[k].value);
  }
  // The classification the renderer gets is the scene's: the lumen ramp starts 60 HU lower (at 110, not 170).
  const TransferTable a = build_transfer_table(shown, v), b = build_transfer_table(scene, v);
  ASSERT_EQ(a.rgb_sigma.size(), b.rgb_sigma.size());
  EXPECT_EQ(a.v0, b.v0);
  EXPECT_EQ(a.v1, b.v1);
  for (size_t i = 0; i < a.rgb_sigma.size(); ++i) {
    ASSERT_EQ(a.rgb_sigma[i].w, b.rgb_sigma[i].w) << "entry " << i;
    ASSERT_EQ(a.blur[i], b.blur[i]) << "entry " << i;
  }
}

TEST(KioskView, ControlsMoveTheSceneFromItsStart) {
  Scene scene = default_scene();
  scene.volume.phantom_size = 16;
  Volume v = load_scene_volume(scene);
  KioskView view(scene, v, 64, 48);
  ControlRegistry c;
  view.configure(c);
  Scene s0 = view.scene_for(c, 64, 48);
  RenderParams p0 = build_render_params(s0, v), ref = build_render_params([&] {
    Scene r = scene;
    r.quality.width = 64;
    r.quality.height = 48;
    return r;
  }(), v);
  EXPECT_NEAR(length(p0.camera.position - ref.camera.position), 0, 1e-3);  // untouched controls = the scene
  EXPECT_NEAR(p0.lens.focus_mm, ref.lens.focus_mm, 1e-3);
  c.apply({"camera.zoom", ControlChange::Absolute, 1, 1, "t"});
  RenderParams p1 = build_render_params(view.scene_for(c, 64, 48), v);
  const Vec3 target = ref.camera.position + ref.camera.forward * view.start_distance_mm();
  EXPECT_NEAR(length(p1.camera.position - target), 0.5f * view.start_distance_mm(), 1e-2);  // zoom 1 = half distance
  c.apply({"aperture", ControlChange::Absolute, 7, 1, "t"});
  EXPECT_EQ(build_render_params(view.scene_for(c, 64, 48), v).lens.aperture_mm, 7.f);
  EXPECT_TRUE(build_render_params(view.scene_for(c, 64, 48), v).dof);
}

// Zooming keeps the point in focus: the world point at the focus distance along the view axis is the same
// before and after (it stays inside the volume instead of being left behind).
TEST(KioskView, FocusStaysOnThePointInFocusWhenZooming) {
  Scene scene = default_scene();
  scene.volume.phantom_size = 16;
  Volume v = load_scene_volume(scene);
  KioskView view(scene, v, 64, 48);
  ControlRegistry c;
  view.configure(c);
  auto focus_point = [&] {
    RenderParams p = build_render_params(view.scene_for(c, 64, 48), v);
    return p.camera.position + p.camera.forward * p.lens.focus_mm;
  };
  const Vec3 before = focus_point();
  for (double z : {0.5, 1.0, 0.2, -0.3}) {
    const double z0 = c.value("camera.zoom");
    c.apply({"camera.zoom", ControlChange::Absolute, z, 1, "t"});
    EXPECT_TRUE(keep_focus_through_zoom(c, view, z0));
    EXPECT_NEAR(length(focus_point() - before), 0, 1e-2) << "zoom " << z;
  }
  EXPECT_FALSE(keep_focus_through_zoom(c, view, c.value("camera.zoom")));  // no zoom change: focus untouched
}

TEST(KeyboardMouse, KeysAndDragsBecomeControlEvents) {
  KeyboardMouse km;
  UiEvent down{UiEvent::KeyDown};
  down.key = 'F';
  down.time_ns = 77;
  auto e = km.translate(down);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].control, "focus_distance");
  EXPECT_EQ(e[0].change, ControlChange::Relative);
  EXPECT_GT(e[0].value, 0);
  EXPECT_EQ(e[0].time_ns, 77);
  UiEvent snap{UiEvent::KeyRepeat};
  snap.key = keys::F12;
  EXPECT_TRUE(km.translate(snap).empty());  // a held key does not repeat one-shot actions
  UiEvent b{UiEvent::ButtonDown};
  b.key = 0;
  b.x = 10;
  km.translate(b);
  UiEvent m{UiEvent::PointerMove};
  m.x = 30;
  m.y = 0;
  e = km.translate(m);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].control, "camera.yaw");
  EXPECT_NEAR(e[0].value, 5, 1e-9);
  UiEvent mid{UiEvent::ButtonDown};
  mid.key = 2;
  mid.x = 12;
  mid.y = 34;
  e = km.translate(mid);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].control, "focus.pick");
  EXPECT_TRUE(km.pick_at_pointer());
  EXPECT_EQ(km.pick_y(), 34);
}

TEST(JetsonReport, ParsesNvpmodelAndFlagsLowPowerModes) {
  JetsonPower maxn = parse_nvpmodel_query("NV Power Mode: MAXN\n0\n");
  EXPECT_TRUE(maxn.is_jetson);
  EXPECT_EQ(maxn.mode_name, "MAXN");
  EXPECT_EQ(maxn.mode_id, 0);
  EXPECT_TRUE(maxn.max_mode);
  JetsonPower low = parse_nvpmodel_query("NVPM WARN: something\nNV Power Mode: 15W\n2\n");
  EXPECT_EQ(low.mode_name, "15W");
  EXPECT_EQ(low.mode_id, 2);
  EXPECT_FALSE(low.max_mode);
  EXPECT_FALSE(parse_nvpmodel_query("command not found").is_jetson);
}

}  // namespace
}  // namespace fdvr
