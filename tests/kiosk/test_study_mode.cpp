// Study mode pieces without a display: the author's scene serialization (round trip), the method code
// of a scene, and the click's patient-space point (checked against the sphere phantom's analytic surface).
#include <gtest/gtest.h>

#include <cmath>

#include "app/kiosk/study_pick.h"
#include "app/kiosk/study_scene_toml.h"
#include "app/scene/phantoms.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"

namespace fdvr {
namespace {

TEST(StudySceneToml, RoundTripKeepsEveryKey) {
  Scene s = parse_scene_text(R"(
[volume]
source = "phantom:ct-angiography"
phantom_size = 48
[tf]
preset = "ct-angiography"
level_shift = 12.5
[tf.blur]
bone = 7
[camera]
target = [-45.0, 10.0, 18.0]
yaw = 29
pitch = -12.25
roll = 3
distance = 260
fov = 25
[clip]
crop_min = [0.1, 0.0, 0.2]
[[clip.plane]]
normal = [0.0, 1.0, 0.0]
point = [0.0, -20.0, 0.0]
[lens]
aperture_mm = 6.5
focal_length_mm = 150
focus_mm = 255
half_range_mm = 4
n_max = 20
[effects]
dof = "stochastic"
tfbb = true
fbcc = "discrete-yellow-cyan"
fbcc_strength = 2.5
edge = "dark"
[quality]
width = 200
height = 150
frames = 4
)",
                             "<test>");
  const std::string text = scene_to_toml(s);
  Scene b = parse_scene_text(text, "<round trip>");
  EXPECT_EQ(b.volume.source, s.volume.source);
  EXPECT_EQ(b.volume.phantom_size, 48);
  ASSERT_EQ(b.tf.materials.size(), s.tf.materials.size());
  for (size_t i = 0; i < s.tf.materials.size(); ++i) {
    EXPECT_EQ(b.tf.materials[i].name, s.tf.materials[i].name);
    EXPECT_EQ(b.tf.materials[i].blur, s.tf.materials[i].blur);
    ASSERT_EQ(b.tf.materials[i].opacity.size(), s.tf.materials[i].opacity.size());
    for (size_t k = 0; k < s.tf.materials[i].opacity.size(); ++k) {
      EXPECT_EQ(b.tf.materials[i].opacity[k].value, s.tf.materials[i].opacity[k].value);
      EXPECT_EQ(b.tf.materials[i].opacity[k].opacity, s.tf.materials[i].opacity[k].opacity);
    }
    EXPECT_EQ(b.tf.materials[i].color.x, s.tf.materials[i].color.x);
  }
  EXPECT_EQ(b.tf.level_shift, 12.5f);
  EXPECT_EQ(b.tf_preset, "ct-angiography");
  EXPECT_EQ(b.camera.target->x, -45.f);
  EXPECT_EQ(b.camera.pitch_deg, -12.25f);
  EXPECT_EQ(*b.camera.distance_mm, 260.f);
  EXPECT_EQ(b.camera.fov_deg, 25.f);
  EXPECT_EQ(b.clip.crop_min.x, s.clip.crop_min.x);
  ASSERT_EQ(b.clip.planes.size(), 1u);
  EXPECT_EQ(b.clip.planes[0].point.y, -20.f);
  EXPECT_EQ(b.lens.aperture_mm, 6.5f);
  EXPECT_EQ(*b.lens.focal_length_mm, 150.f);
  EXPECT_FALSE(b.lens.magnification.has_value());
  EXPECT_EQ(*b.lens.focus_mm, 255.f);
  EXPECT_EQ(b.lens.half_range_mm, 4.f);
  EXPECT_EQ(b.lens.n_max, 20);
  EXPECT_EQ(b.effects.dof, "stochastic");
  EXPECT_TRUE(b.effects.tfbb);
  EXPECT_EQ(b.effects.fbcc, FbccMode::DiscreteYellowCyan);
  EXPECT_EQ(b.effects.fbcc_strength, 2.5f);
  EXPECT_EQ(b.effects.edge, EdgeColor::Dark);
  EXPECT_EQ(b.quality.width, 200);
  EXPECT_EQ(b.quality.frames, 4);
  // The same render parameters, so the saved case shows what the author saw.
  Volume v = load_scene_volume(s);
  RenderParams ps = build_render_params(s, v), pb = build_render_params(b, v);
  EXPECT_EQ(ps.camera.position.x, pb.camera.position.x);
  EXPECT_EQ(ps.camera.position.z, pb.camera.position.z);
  EXPECT_EQ(ps.step_mm, pb.step_mm);
  // Written a second time, the text is the same (stable output for diffs of study files).
  EXPECT_EQ(scene_to_toml(b), text);
}

TEST(StudySceneToml, VolumeFilesBecomeRelativeToTheStudyFolder) {
  Scene s = default_scene();
  s.volume.source = "/data/scans/case1/ct.nii.gz";
  EXPECT_NE(scene_to_toml(s, "/data/scans").find("source = 'case1/ct.nii.gz'"), std::string::npos) << scene_to_toml(s, "/data/scans");
}

TEST(StudyMethodCode, FollowsTheEffects) {
  Scene s = default_scene();  // angiography preset: blur levels 1, 5, 9
  s.effects.tfbb = false;
  s.lens.aperture_mm = 0;
  EXPECT_EQ(method_code_of(s), "FF/NCC");
  s.effects.tfbb = true;
  EXPECT_EQ(method_code_of(s), "TFBB/NCC");
  s.effects.fbcc = FbccMode::GradientRedBlue;
  EXPECT_EQ(method_code_of(s), "TFBB/RFBO+");
  s.lens.aperture_mm = 5;
  s.effects.dof = "stochastic";
  EXPECT_EQ(method_code_of(s), "TFBB+DoF/RFBO+");
  s.effects.dof = "off";  // an aperture without DoF blurs nothing
  s.effects.fbcc = FbccMode::DiscreteRedBlue;
  EXPECT_EQ(method_code_of(s), "TFBB/RFBO");
  for (Material& m : s.tf.materials) m.blur = 1;  // TFBB on but nothing blurred: no TFBB to see
  s.effects.dof = "stochastic";
  s.effects.fbcc = FbccMode::DiscreteYellowCyan;
  EXPECT_EQ(method_code_of(s), "DoF/YFCO");
}

// The sphere phantom: value 1 inside a ball of radius 80 mm about the origin. A click's point must lie on
// that surface (within the ray step and the one-voxel partial-volume edge) and on the clicked pixel's ray.
TEST(StudyPick, ClickPointLiesOnTheSphereSurfaceAndOnTheRay) {
  Scene s = parse_scene_text(R"(
[volume]
source = "phantom:sphere"
phantom_size = 64
[tf]
units = "raw"
[[tf.material]]
name = "ball"
color = [1.0, 1.0, 1.0]
opacity = [[0.45, 0.0], [0.55, 1.0], [2.0, 1.0]]
[camera]
yaw = 30
pitch = 20
[quality]
width = 96
height = 80
step_mm = 0.25
)",
                             "<sphere>");
  Volume v = load_scene_volume(s);
  RenderParams p = build_render_params(s, v);
  TransferTable t = build_transfer_table(s, v);
  const double radius = kSphereRadiusFraction * kPhantomExtentMm, voxel = kPhantomExtentMm / 64;
  int hits = 0;
  for (double u : {0.5, 0.42, 0.61}) {
    for (double w : {0.5, 0.38, 0.57}) {
      StudyPick k = pick_patient_point(p, v, t, u, w);
      ASSERT_TRUE(k.patient_mm) << u << "," << w;
      const auto& x = *k.patient_mm;
      const double r = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
      EXPECT_NEAR(r, radius, voxel) << "at (" << u << ", " << w << ")";
      // On the ray: the offset from the camera is parallel to the pixel's direction and at the hit's depth.
      const Vec3 d{float(x[0]) - p.camera.position.x, float(x[1]) - p.camera.position.y, float(x[2]) - p.camera.position.z};
      EXPECT_NEAR(dot(d, p.camera.forward), k.depth_mm, 1e-3 * k.depth_mm);
      const double px = dot(d, p.camera.right) / (k.depth_mm * p.camera.pixel_pitch) + 0.5 * p.camera.width;
      const double py = 0.5 * p.camera.height - dot(d, p.camera.up) / (k.depth_mm * p.camera.pixel_pitch);
      EXPECT_NEAR(px, (std::floor(u * p.camera.width) + 0.5), 1e-2);
      EXPECT_NEAR(py, (std::floor(w * p.camera.height) + 0.5), 1e-2);
      EXPECT_NEAR(k.mm_per_pixel, p.camera.pixel_pitch * k.depth_mm, 1e-9);
      ++hits;
    }
  }
  EXPECT_EQ(hits, 9);
  // The sphere's centre is closer than its silhouette's edge: a centre click is nearer than one off-centre.
  EXPECT_LT(pick_patient_point(p, v, t, 0.5, 0.5).depth_mm, pick_patient_point(p, v, t, 0.62, 0.5).depth_mm);
  // Beyond the silhouette (the image corner) there is nothing: the click has no patient point.
  EXPECT_FALSE(pick_patient_point(p, v, t, 0.01, 0.01).patient_mm);
  EXPECT_FALSE(pick_patient_point(p, v, t, 1.5, 0.5).patient_mm);
}

}  // namespace
}  // namespace fdvr
