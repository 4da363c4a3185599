// Hardware-input captures drive a headless kiosk: the ShuttleXpress capture (10 jog detents through the 255 -> 0
// wrap, the ring at +7 for 0.2 s, unplug and replug, 3 more detents) replays through the shipped shuttle bindings
// (config/bindings/shuttle.toml) to the control values that layout and binding imply.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

TEST(KioskReplay, ShuttleCaptureSetsApertureAndBlurAndSurvivesTheUnplug) {
  const std::string dir = temp_dir("kiosk_replay");
  const std::string src = FOCUSDVR_SOURCE_DIR;
  std::ofstream(dir + "/kiosk.toml") << "[scene]\nbindings = \"" << src << "/config/bindings/shuttle.toml\"\n";
  // The capture lasts 2 s; a headless kiosk stops once its view has converged and its script has ended, so a
  // script event at 3 s keeps it running until the whole capture has played.
  std::ofstream(dir + "/wait.script") << "3000 camera.yaw add 0\nconverged snapshot trigger\n";
  Child k = spawn({FOCUSDVR_KIOSK_BIN, "--config", dir + "/kiosk.toml", "--display", "headless", "--size", "64x48",
                   "--backend", "cpu", "--set", "volume.phantom_size=32", "--snapshot-dir", dir, "--state-file",
                   dir + "/state.toml", "--replay", src + "/tests/input/fixtures/shuttlexpress_unplug.hid",
                   "--script", dir + "/wait.script", "--dump-state", dir + "/dump.json"},
                  dir + "/log.txt");
  const int rc = wait_for(k, 240);
  if (rc == 1 && read_file(dir + "/log.txt").find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here: " << read_file(dir + "/log.txt");
  ASSERT_EQ(rc, 0) << "the kiosk must survive the unplug in the middle of the capture:\n" << read_file(dir + "/log.txt");
  auto state = nlohmann::json::parse(read_file(dir + "/dump.json"));
  const auto& c = state["controls"];
  // Ring at +7 (full turn) for 0.2 s at 6 mm/s (power curve: (7/7)^2 = 1): aperture 60 (the first-run scene's)
  // -> 61.2 mm.
  EXPECT_NEAR(c["aperture"].get<double>(), 61.2, 0.05);
  // 13 jog detents in all (10 before the unplug, 3 after), one blur level each, on the selected material (index 0,
  // the angiography preset's vessel wall, blur 5): 5 + 13 = 18.
  EXPECT_EQ(c["material.0.blur"].get<double>(), 18.0);
}

}  // namespace
}  // namespace fdvr
