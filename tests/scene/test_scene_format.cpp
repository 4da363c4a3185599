// The scene format: the documented example parses, every mistake names its key, overrides and presets work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "app/scene/phantoms.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "platform/error.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    Scene s = parse_scene_text(apply_overrides(text, overrides), "scene.toml");
    Volume v = load_scene_volume(s);
    build_render_params(s, v);
    build_transfer_table(s, v);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTiny = "[volume]\nsource = \"phantom:ct-angiography\"\nphantom_size = 16\n";

TEST(SceneFormat, TheDocumentedExampleParses) {
  std::ifstream f(std::string(FOCUSDVR_SOURCE_DIR) + "/app/scene/SCENE.md");
  ASSERT_TRUE(f) << "app/scene/SCENE.md";
  std::stringstream ss;
  ss << f.rdbuf();
  std::string md = ss.str();
  size_t a = md.find("```toml\n"), b = md.find("```", a + 8);
  ASSERT_NE(a, std::string::npos);
  std::string example = md.substr(a + 8, b - a - 8);
  Scene s = parse_scene_text(apply_overrides(example, {"volume.phantom_size=16"}), "SCENE.md");
  EXPECT_EQ(s.effects.dof, "off");
  EXPECT_EQ(s.tf.materials.size(), 1u);
  EXPECT_EQ(s.clip.planes.size(), 1u);
  EXPECT_EQ(error_of(example, {"volume.phantom_size=16"}), "");
}

TEST(SceneFormat, UnknownKeysAreErrorsNamingTheKey) {
  EXPECT_THAT(error_of(std::string(kTiny) + "[lens]\napperture_mm = 3\n"), HasSubstr("lens.apperture_mm"));
  EXPECT_THAT(error_of(std::string(kTiny) + "[lense]\n"), HasSubstr("\"lense\""));
  EXPECT_THAT(error_of(std::string(kTiny) + "[[tf.material]]\nname = \"a\"\nopacity = [[0, 1]]\ncolour = [1, 0, 0]\n"),
              HasSubstr("tf.material[0].colour"));
}

TEST(SceneFormat, OutOfRangeAndMistypedValuesNameTheKey) {
  EXPECT_THAT(error_of(kTiny, {"lens.n_max=90"}), HasSubstr("lens.n_max"));
  EXPECT_THAT(error_of(kTiny, {"lens.aperture_mm=-1"}), HasSubstr("lens.aperture_mm"));
  EXPECT_THAT(error_of(kTiny, {"camera.fov=180"}), HasSubstr("camera.fov"));
  EXPECT_THAT(error_of(kTiny, {"quality.width=0"}), HasSubstr("quality.width"));
  EXPECT_THAT(error_of(kTiny, {"effects.dof=blurry"}), HasSubstr("effects.dof"));
  EXPECT_THAT(error_of(kTiny, {"effects.tfbb=3"}), HasSubstr("effects.tfbb"));
  EXPECT_THAT(error_of(kTiny, {"effects.fbcc_strength=6"}), HasSubstr("effects.fbcc_strength"));
  EXPECT_THAT(error_of(kTiny, {"clip.crop_min=[0.6, 0, 0]", "clip.crop_max=[0.5, 1, 1]"}), HasSubstr("clip.crop_max"));
  EXPECT_THAT(error_of(kTiny, {"tf.blur.lumen=99"}), HasSubstr("tf.blur.lumen"));
  EXPECT_THAT(error_of(kTiny, {"tf.blur.nonexistent=2"}), HasSubstr("tf.blur.nonexistent"));
  EXPECT_THAT(error_of(kTiny, {"lens.focal_length_mm=10", "lens.magnification=2"}), HasSubstr("lens.magnification"));
  EXPECT_THAT(error_of("[quality\nwidth = 3\n"), HasSubstr("scene"));  // TOML syntax error: file and line
  EXPECT_THAT(error_of(kTiny, {"novalue"}), HasSubstr("dotted.key=value"));
}

TEST(SceneFormat, EmptySpaceSkippingIsTrueFalseOrAuto) {
  auto mode = [](const std::vector<std::string>& o) {
    return parse_scene_text(apply_overrides(kTiny, o), "scene.toml").quality.empty_space_skipping;
  };
  EXPECT_EQ(mode({}), SkipMode::Auto);
  EXPECT_EQ(mode({"quality.empty_space_skipping=true"}), SkipMode::On);
  EXPECT_EQ(mode({"quality.empty_space_skipping=false"}), SkipMode::Off);
  EXPECT_EQ(mode({"quality.empty_space_skipping=\"auto\""}), SkipMode::Auto);
  EXPECT_THAT(error_of(kTiny, {"quality.empty_space_skipping=sometimes"}), HasSubstr("quality.empty_space_skipping"));
  EXPECT_THAT(error_of(kTiny, {"quality.empty_space_skipping=1"}), HasSubstr("must be true, false or \"auto\""));
  // A one-shot render has nothing to time: "auto" skips, as true does; false does not.
  Scene s = parse_scene_text(kTiny, "scene.toml");
  Volume v = load_scene_volume(s);
  EXPECT_TRUE(build_render_params(s, v).empty_space_skipping);
  s.quality.empty_space_skipping = SkipMode::Off;
  EXPECT_FALSE(build_render_params(s, v).empty_space_skipping);
}

TEST(SceneFormat, OverridesReachEveryKey) {
  Scene s = parse_scene_text(apply_overrides(kTiny, {"effects.dof=stochastic", "lens.aperture_mm=12.5",
                                                     "camera.target=[1, 2, 3]", "tf.blur.bone=7"}),
                             "scene.toml");
  EXPECT_EQ(s.effects.dof, "stochastic");
  EXPECT_FLOAT_EQ(s.lens.aperture_mm, 12.5f);
  ASSERT_TRUE(s.camera.target.has_value());
  EXPECT_FLOAT_EQ(s.camera.target->z, 3.f);
  bool found = false;
  for (const Material& m : s.tf.materials)
    if (m.name == "bone") found = m.blur == 7;
  EXPECT_TRUE(found);
}

TEST(SceneFormat, PresetsStateTheirUnitsAndRefuseANonHuVolume) {
  for (const std::string& name : {std::string("ct-angiography"), std::string("bone"), std::string("soft-tissue")}) {
    Scene s = default_scene();
    apply_preset(s, name);
    EXPECT_EQ(s.tf.units, "HU") << name;
    EXPECT_FALSE(s.tf.materials.empty()) << name;
  }
  EXPECT_THAT(error_of(kTiny, {"tf.preset=lungs"}), HasSubstr("lungs"));
  // A raw-valued volume (the slab phantom) with an HU preset: a clear message that says how to state the mapping.
  std::string msg = error_of("[volume]\nsource = \"phantom:slab\"\nphantom_size = 16\n[tf]\npreset = \"bone\"\n");
  EXPECT_THAT(msg, HasSubstr("HU"));
  EXPECT_THAT(msg, HasSubstr("volume.mapping"));
}

TEST(SceneFormat, MissingVolumeFileIsNamed) {
  EXPECT_THAT(error_of("[volume]\nsource = \"no/such/scan.nii.gz\"\n"), HasSubstr("scan.nii.gz"));
}

}  // namespace
}  // namespace fdvr

namespace fdvr {
namespace {

// Messages a newcomer can act on: the nearest known key, and for a missing volume both what the scene
// wrote and the folder it was looked for in.
TEST(SceneMessages, AnUnknownKeySuggestsTheNearestKnownOne) {
  EXPECT_THAT(error_of(std::string(kTiny) + "[lens]\naperture = 4\n"),
              HasSubstr("unknown key \"lens.aperture\" (did you mean \"lens.aperture_mm\"?)"));
  EXPECT_THAT(error_of(std::string(kTiny) + "[camera]\nyaww = 4\n"), HasSubstr("(did you mean \"camera.yaw\"?)"));
  // Nothing close: no guess.
  EXPECT_EQ(error_of(std::string(kTiny) + "[lens]\nzzzzzzzzzz = 1\n").find("did you mean"), std::string::npos);
}

TEST(SceneMessages, AMissingVolumeNamesWhatWasWrittenAndWhereItLooked) {
  const std::string e = error_of("[volume]\nsource = \"scans/none.nii.gz\"\n");
  EXPECT_THAT(e, HasSubstr("\"scans/none.nii.gz\" (relative to the scene file)"));
  EXPECT_THAT(e, HasSubstr("no such file or folder at /"));  // an absolute path: where it was looked for
  EXPECT_THAT(e, HasSubstr("scans/none.nii.gz"));
}

}  // namespace
}  // namespace fdvr
