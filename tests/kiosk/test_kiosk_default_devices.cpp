// A kiosk with the default configuration (no config file at all: `scene.bindings` unset) works with every
// shipped device family at once: a capture of each (tests/input/fixtures/, written by make_fixtures.py from
// the documented report layouts) replays through the built-in shipped bindings and moves the controls its
// bindings file says, by the amount the capture and the binding imply. A device nobody bound is listed with
// "no bindings", never refused.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <toml++/toml.h>

#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

struct KioskRun {
  int rc = 0;
  nlohmann::json controls, dump;
  std::string log;
};

KioskRun replay(const std::string& tag, const std::vector<std::string>& captures, const std::vector<std::string>& extra = {},
                const std::string& script_head = "") {
  const std::string dir = temp_dir("default_devices_" + tag);
  const std::string fixtures = std::string(FOCUSDVR_SOURCE_DIR) + "/tests/input/fixtures/";
  // The longest capture (powermate.evemu) lasts 4.1 s: a script event at 4.6 s keeps the headless kiosk running
  // until every capture has played.
  std::ofstream(dir + "/wait.script") << script_head << "4600 camera.zoom add 0\n";
  std::vector<std::string> a = {FOCUSDVR_KIOSK_BIN, "--display", "headless", "--size", "64x48", "--backend", "cpu",
                                "--set", "volume.phantom_size=32", "--set", "lens.aperture_mm=0", "--snapshot-dir", dir, "--script", dir + "/wait.script",
                                "--dump-state", dir + "/dump.json"};
  for (const std::string& c : captures) a.insert(a.end(), {"--replay", fixtures + c});
  a.insert(a.end(), extra.begin(), extra.end());
  Child k = spawn(a, dir + "/log.txt");
  KioskRun r;
  r.rc = wait_for(k, 240);
  r.log = read_file(dir + "/log.txt");
  if (r.rc == 0) r.dump = nlohmann::json::parse(read_file(dir + "/dump.json")), r.controls = r.dump["controls"];
  return r;
}

#define SKIP_WITHOUT_EGL(r)                                                           \
  if ((r).rc == 1 && (r).log.find("headless display:") != std::string::npos) \
    GTEST_SKIP() << "no headless EGL here: " << (r).log;

// The start values: the first-run scene's yaw (first_run_scene.cpp), the aperture set above (no DoF: cheap frames).
constexpr double kStartYaw = 25, kStartAperture = 0;

TEST(KioskDefaultDevices, SpaceNavigatorShuttleAndDialMoveTheirControls) {
  KioskRun r = replay("hid", {"spacenavigator.hid", "shuttlexpress_unplug.hid", "surface_dial.hid"});
  SKIP_WITHOUT_EGL(r);
  ASSERT_EQ(r.rc, 0) << r.log;
  // 3D mouse (spacemouse.toml): twist rz = 175 of 350 for 0.5 s -> yaw rate 120 deg/s * shaped deflection,
  // shaped = ((0.5 - 0.05) / 0.95)^1.5 = 0.326: +19.6 degrees (report timing: +-1 degree).
  EXPECT_NEAR(r.controls["camera.yaw"].get<double>(), kStartYaw + 120 * 0.5 * 0.326, 1.0);
  // Shuttle (shuttle.toml): ring +7 for 0.2 s at 6 mm/s -> +1.2 mm aperture; 13 jog detents -> blur 5 + 13.
  // Dial (surface_dial.toml): 30 - 6 = 24 degrees at 0.02 mm/degree -> +0.48 mm aperture.
  EXPECT_NEAR(r.controls["aperture"].get<double>(), kStartAperture + 1.2 + 0.48, 0.05);
  EXPECT_EQ(r.controls["material.0.blur"].get<double>(), 18.0);
  // Each device is named with its bindings file as it connects.
  for (const char* line : {"device 3D mouse connected (spacemouse.toml (built in))",
                           "device shuttle connected (shuttle.toml (built in))",
                           "device Surface Dial connected (surface_dial.toml (built in))"})
    EXPECT_NE(r.log.find(line), std::string::npos) << line << "\n" << r.log;
}

TEST(KioskDefaultDevices, PowerMateTurnsTheFocus) {
  KioskRun base = replay("powermate_base", {});
  KioskRun r = replay("powermate", {"powermate.evemu"});
  SKIP_WITHOUT_EGL(r);
  ASSERT_EQ(base.rc, 0) << base.log;
  ASSERT_EQ(r.rc, 0) << r.log;
  // powermate.toml: 5 counts clockwise, 2 back, 0.5 s apart (gain 1 after each pause) at 0.5 mm per count: +1.5
  // mm; the press toggles the focus lock.
  EXPECT_NEAR(r.controls["focus_distance"].get<double>() - base.controls["focus_distance"].get<double>(), 1.5, 1e-3);
  EXPECT_EQ(r.controls["focus.lock"].get<double>(), 1.0);
  EXPECT_NE(r.log.find("device PowerMate connected (powermate.toml (built in))"), std::string::npos) << r.log;
}

TEST(KioskDefaultDevices, FootPedalStartsAndStopsTheFocusSweep) {
  KioskRun base = replay("pedal_base", {});
  KioskRun r = replay("pedal", {"foot_pedal.hid"});
  SKIP_WITHOUT_EGL(r);
  ASSERT_EQ(base.rc, 0) << base.log;
  ASSERT_EQ(r.rc, 0) << r.log;
  // foot_pedal.toml: key.a triggers focus.sweep; pressed at 0.1 s and again at 1.5 s, the sweep ran 1.4 s of its
  // 4 s period and left the focus elsewhere.
  EXPECT_EQ(r.controls["focus.sweep"].get<double>(), 0.0);
  EXPECT_GT(std::fabs(r.controls["focus_distance"].get<double>() - base.controls["focus_distance"].get<double>()), 1.0);
  EXPECT_NE(r.log.find("device foot switch connected (foot_pedal.toml (built in))"), std::string::npos) << r.log;
}

TEST(KioskDefaultDevices, ADeviceNobodyBoundIsListedNotRefused) {
  const std::string dir = temp_dir("default_devices_unbound");
  const std::string src = FOCUSDVR_SOURCE_DIR;
  std::ofstream(dir + "/kiosk.toml") << "[scene]\nbindings = [\"" << src << "/config/bindings/shuttle.toml\"]\n";
  KioskRun r = replay("unbound_run", {"spacenavigator.hid", "shuttlexpress_unplug.hid"}, {"--config", dir + "/kiosk.toml"});
  SKIP_WITHOUT_EGL(r);
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_NE(r.log.find("device 3Dconnexion SpaceNavigator connected (no bindings)"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("shuttle connected (" + src + "/config/bindings/shuttle.toml)"), std::string::npos) << r.log;
  EXPECT_EQ(r.controls["camera.yaw"].get<double>(), kStartYaw);  // the unbound 3D mouse moved nothing
  EXPECT_NEAR(r.controls["aperture"].get<double>(), kStartAperture + 1.2, 0.05);
}

// Point 11 of the newcomer's list: the help overlay (help.toggle, F1) lists what each connected device does, from
// its bindings file. Checked against the shipped files read here with toml++: one row per binding, in file
// order, naming the file's input; the amounts and units are the file's.
TEST(KioskDefaultDevices, TheHelpSaysWhatEachConnectedDevicesInputsDo) {
  KioskRun r = replay("help", {"powermate.evemu", "spacenavigator.hid"}, {}, "0 help.toggle trigger\n");
  SKIP_WITHOUT_EGL(r);
  ASSERT_EQ(r.rc, 0) << r.log;
  const nlohmann::json& help = r.dump["help"];
  EXPECT_TRUE(help["visible"].get<bool>());
  auto device = [&](const std::string& name) {
    for (const auto& d : help["devices"])
      if (d["name"] == name) return d;
    ADD_FAILURE() << name << " is not in the help: " << help.dump(1);
    return nlohmann::json();
  };
  auto binds = [](const std::string& file) {
    return *toml::parse_file(std::string(FOCUSDVR_SOURCE_DIR) + "/config/bindings/" + file)["device"][0]["bind"].as_array();
  };
  const nlohmann::json pm = device("PowerMate"), mouse = device("3D mouse");
  const toml::array pm_binds = binds("powermate.toml"), mouse_binds = binds("spacemouse.toml");
  ASSERT_EQ(pm["rows"].size(), pm_binds.size());
  ASSERT_EQ(mouse["rows"].size(), mouse_binds.size());
  for (size_t i = 0; i < pm_binds.size(); ++i)
    EXPECT_EQ(pm["rows"][i]["input"], pm_binds[i].as_table()->at("input").value<std::string>().value()) << i;
  for (size_t i = 0; i < mouse_binds.size(); ++i)
    EXPECT_EQ(mouse["rows"][i]["input"], mouse_binds[i].as_table()->at("input").value<std::string>().value()) << i;
  // The knob's first binding: relative, 0.5 mm per count with acceleration.
  const double pm_sens = pm_binds[0].as_table()->at("sensitivity").value<double>().value();
  EXPECT_EQ(pm["rows"][0]["what"], "focus distance, " + std::to_string(pm_sens).substr(0, 3) +
                                       " mm per step, faster when turned fast");
  EXPECT_NE(pm["rows"][1]["what"].get<std::string>().find("in the study browser"), std::string::npos);
  EXPECT_EQ(pm["rows"][3]["what"], "focus lock on / off");
  // The 3D mouse: a rate binding in degrees per second; layered bindings say their mode, the current one "now".
  EXPECT_EQ(mouse["rows"][0]["what"], "camera yaw, up to 120 degrees/s at full deflection");
  EXPECT_NE(mouse["rows"][1]["what"].get<std::string>().find("[view mode]"), std::string::npos);
  EXPECT_TRUE(mouse["rows"][1]["active"].get<bool>());
  EXPECT_NE(mouse["rows"][3]["what"].get<std::string>().find("[lens mode]"), std::string::npos);
  EXPECT_FALSE(mouse["rows"][3]["active"].get<bool>());  // the mouse is in its first layer, "view"
  EXPECT_EQ(mouse["state"], "replay ended, view mode");  // dumped at exit, after the capture
  // The shipped devices that are not connected are named.
  const auto& absent = help["absent"];
  for (const char* name : {"shuttle", "Surface Dial", "foot switch"})
    EXPECT_NE(std::find(absent.begin(), absent.end(), name), absent.end()) << name << ": " << absent.dump();
  EXPECT_EQ(std::find(absent.begin(), absent.end(), "PowerMate"), absent.end());
}

}  // namespace
}  // namespace fdvr
