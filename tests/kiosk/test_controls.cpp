#include <gtest/gtest.h>

#include <cmath>

#include "app/kiosk/controls.h"

namespace fdvr {
namespace {

ControlEvent ev(const std::string& c, ControlChange ch, double v = 0, std::int64_t t = 1) { return {c, ch, v, t, "test"}; }

TEST(ControlRegistry, EveryNameOfTheVocabularyExistsWithUnits) {
  ControlRegistry r;
  for (const char* n : {"focus_distance", "aperture", "focus_half_range", "material.select", "material.blur", "fbcc.mode",
                        "fbcc.strength", "edge.color", "camera.yaw", "camera.pitch", "camera.roll", "camera.pan_x",
                        "camera.pan_y", "camera.zoom", "focus.pick", "focus.sweep", "focus.lock", "preset.next", "snapshot",
                        "reset", "study.yes", "study.no", "study.next"})
    EXPECT_TRUE(r.has(n)) << n;
  EXPECT_EQ(r.find("focus_distance")->units, "mm");
  EXPECT_EQ(r.find("camera.yaw")->units, "degrees");
  EXPECT_EQ(r.find("camera.zoom")->units, "log2");
}

TEST(ControlRegistry, ContinuousControlsClampAndReportIt) {
  ControlRegistry r;
  r.set_range("aperture", 0, 20, 4);
  r.reset_to_defaults();
  EXPECT_EQ(r.value("aperture"), 4);
  ControlOutcome o = r.apply(ev("aperture", ControlChange::Relative, 3));
  EXPECT_TRUE(o.changed);
  EXPECT_FALSE(o.clamped);
  EXPECT_EQ(r.value("aperture"), 7);
  o = r.apply(ev("aperture", ControlChange::Absolute, 50));
  EXPECT_TRUE(o.clamped);
  EXPECT_EQ(r.value("aperture"), 20);
  o = r.apply(ev("aperture", ControlChange::Relative, -100));
  EXPECT_TRUE(o.clamped);
  EXPECT_EQ(r.value("aperture"), 0);
  o = r.apply(ev("aperture", ControlChange::Relative, -1));  // already at the bound: nothing changes
  EXPECT_FALSE(o.changed);
}

TEST(ControlRegistry, NonFiniteValuesNeverReachTheScene) {
  ControlRegistry r;
  r.set_range("aperture", 0, 20, 4);
  r.reset_to_defaults();
  r.apply(ev("aperture", ControlChange::Absolute, std::nan("")));
  EXPECT_EQ(r.value("aperture"), 4);
  r.apply(ev("aperture", ControlChange::Relative, INFINITY));
  EXPECT_TRUE(std::isfinite(r.value("aperture")));
}

TEST(ControlRegistry, AnglesWrapAndIndicesCycle) {
  ControlRegistry r;
  r.apply(ev("camera.yaw", ControlChange::Absolute, 170));
  r.apply(ev("camera.yaw", ControlChange::Relative, 20));
  EXPECT_NEAR(r.value("camera.yaw"), -170, 1e-9);
  r.apply(ev("camera.pitch", ControlChange::Relative, 500));  // pitch clamps (no flipping over the pole)
  EXPECT_EQ(r.value("camera.pitch"), 89);
  r.apply(ev("fbcc.mode", ControlChange::Absolute, 3));
  r.apply(ev("fbcc.mode", ControlChange::Trigger));  // trigger cycles
  EXPECT_EQ(r.value("fbcc.mode"), 0);
  r.apply(ev("edge.color", ControlChange::Relative, -1));
  EXPECT_EQ(r.value("edge.color"), 2);
  EXPECT_EQ(format_value(*r.find("edge.color"), 2), "light");
  EXPECT_EQ(format_value(*r.find("fbcc.mode"), 1), "gradient-red-blue");
  EXPECT_EQ(format_value(*r.find("focus_distance"), 512.25), "512.2 mm");
}

TEST(ControlRegistry, MaterialBlurActsOnTheSelectedMaterial) {
  ControlRegistry r;
  r.set_materials({"skin", "vessel", "bone"}, {1, 3, 5}, 12);
  EXPECT_EQ(r.value("material.blur"), 1);
  r.apply(ev("material.select", ControlChange::Relative, 2));
  EXPECT_EQ(r.value("material.blur"), 5);
  ControlOutcome o = r.apply(ev("material.blur", ControlChange::Relative, 100));
  EXPECT_EQ(o.control, "material.2.blur");
  EXPECT_EQ(r.value("material.2.blur"), 12);  // clamped to n_max
  EXPECT_EQ(r.value("material.1.blur"), 3);
  r.apply(ev("material.select", ControlChange::Relative, 1));  // wraps to the first material
  EXPECT_EQ(r.value("material.select"), 0);
}

TEST(ControlRegistry, FocusLockIgnoresFocusChangesOnly) {
  ControlRegistry r;
  r.set_range("focus_distance", 100, 900, 500);
  r.reset_to_defaults();
  r.apply(ev("focus.lock", ControlChange::Trigger));
  EXPECT_EQ(r.value("focus.lock"), 1);
  ControlOutcome o = r.apply(ev("focus_distance", ControlChange::Relative, 10));
  EXPECT_TRUE(o.ignored);
  EXPECT_EQ(r.value("focus_distance"), 500);
  EXPECT_TRUE(r.apply(ev("focus.pick", ControlChange::Trigger)).ignored);
  EXPECT_TRUE(r.apply(ev("aperture", ControlChange::Relative, 1)).changed);
  r.apply(ev("focus.lock", ControlChange::Trigger));
  r.apply(ev("focus_distance", ControlChange::Relative, 10));
  EXPECT_EQ(r.value("focus_distance"), 510);
}

TEST(ControlRegistry, HoldSetsTogglesAndTriggersFireOnPressOnly) {
  ControlRegistry r;
  r.apply(ev("focus.sweep", ControlChange::Hold, 1));
  EXPECT_EQ(r.value("focus.sweep"), 1);
  r.apply(ev("focus.sweep", ControlChange::Hold, 0));
  EXPECT_EQ(r.value("focus.sweep"), 0);
  EXPECT_EQ(r.apply(ev("snapshot", ControlChange::Hold, 1)).action, "snapshot");
  EXPECT_EQ(r.apply(ev("snapshot", ControlChange::Hold, 0)).action, "");
  EXPECT_FALSE(r.apply(ev("no.such.control", ControlChange::Trigger)).known);
}

TEST(ControlRegistry, PersistedValuesRoundTripAndAreClamped) {
  ControlRegistry a;
  a.set_range("aperture", 0, 20, 4);
  a.reset_to_defaults();
  a.apply(ev("aperture", ControlChange::Absolute, 9));
  a.apply(ev("camera.yaw", ControlChange::Absolute, 33));
  auto saved = a.persisted_values();
  EXPECT_EQ(saved.count("snapshot"), 0u);  // triggers are not state
  EXPECT_EQ(saved.count("focus.sweep"), 0u);  // a sweep is not resumed after a restart
  ControlRegistry b;
  b.set_range("aperture", 0, 5, 1);
  b.restore(saved);
  EXPECT_EQ(b.value("camera.yaw"), 33);
  EXPECT_EQ(b.value("aperture"), 5);  // restored into this scene's range
}

}  // namespace
}  // namespace fdvr
