// Every shipped HID device family through the kernel: a capture played as a uhid device (focusdvr-uhid-play),
// found by the running kiosk through hidapi/hidraw, decoded with the shipped bindings, unplugged mid-stream and
// plugged back (guest/hid.sh, one boot). The state dumps taken after each device show what the kiosk made of it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "guest_suite.h"

namespace fdvr::vmlab {
namespace {

class VmLabHid : public GuestSuite<VmLabHid> {
 public:
  static GuestSpec guest() { return {"hid", "hid.sh", 480, {}, "320x200"}; }

 protected:
  // Checks common to every family: the player ran to its end with the device created twice (plugged, unplugged,
  // plugged back), the kiosk's entry for it connected twice more than before, read reports, made events, and is
  // connected at the end (the replug resumed).
  static void expect_found_and_replugged(const std::string& capture, const nlohmann::json& before,
                                         const nlohmann::json& after, const std::string& entry) {
    SCOPED_TRACE(capture);
    EXPECT_EQ(text(capture + ".rc"), "0\n") << text(capture + ".err");
    EXPECT_NE(text(capture + ".err").find("device created 2 time(s)"), std::string::npos) << text(capture + ".err");
    const nlohmann::json b = device(before, entry), a = device(after, entry);
    ASSERT_FALSE(a.empty()) << "no device entry \"" << entry << "\": " << after.dump(1);
    EXPECT_EQ(a.value("connects", 0) - b.value("connects", 0), 2) << a.dump();
    EXPECT_GT(a.value("reports", 0), 0) << a.dump();  // counted per connection
    EXPECT_GT(a.value("events", 0) - b.value("events", 0), 0) << a.dump();
    EXPECT_NE(a.value("path", "").find("/dev/hidraw"), std::string::npos) << a.dump();
  }
};

TEST_F(VmLabHid, KioskRanWithTheShippedBindings) {
  EXPECT_EQ(text("kiosk.rc"), "0\n") << text("kiosk.log");
  // An entry appears when its device is first found: none at the start, one per shipped family at the end.
  EXPECT_EQ(dump("dump-0-start.json")["devices"].size(), 0u) << text("kiosk.log");
  const nlohmann::json d = dump("dump-5-knob_box.json");
  EXPECT_EQ(device(d, "3D mouse").value("driver", ""), "spacemouse") << d.dump(1);
  EXPECT_EQ(device(d, "shuttle").value("driver", ""), "shuttle");
  EXPECT_EQ(device(d, "Surface Dial").value("driver", ""), "radial");
  EXPECT_EQ(device(d, "knob box").value("driver", ""), "hid");
}

// Split layout (report 1 translation, report 2 rotation): the twist (rz) turns the camera; the LED goes on
// through an output report the kernel hands back to the player.
TEST_F(VmLabHid, SpaceNavigatorSplitReports) {
  const nlohmann::json b = dump("dump-0-start.json"), a = dump("dump-1-spacenavigator.json");
  expect_found_and_replugged("spacenavigator", b, a, "3D mouse");
  EXPECT_GT(std::abs(control(a, "camera.yaw") - control(b, "camera.yaw")), 1.0) << a["controls"].dump();
  EXPECT_NE(text("spacenavigator.out").find("output: 04 01"), std::string::npos) << text("spacenavigator.out");
}

// Combined layout (one 13-byte report 1 with all six axes): the tilt (rx) pitches the camera.
TEST_F(VmLabHid, SpaceMouseWirelessCombinedReport) {
  const nlohmann::json b = dump("dump-1-spacenavigator.json"), a = dump("dump-2-spacemouse_wireless.json");
  expect_found_and_replugged("spacemouse_wireless", b, a, "3D mouse");
  EXPECT_GT(std::abs(control(a, "camera.pitch") - control(b, "camera.pitch")), 1.0) << a["controls"].dump();
  EXPECT_NE(text("spacemouse_wireless.out").find("output: 04 01"), std::string::npos);
}

// ShuttleXpress: 10 jog detents before the unplug, 3 after (a replugged device's counter starts anywhere: its
// first report is a new reference, not a jump) step the selected material's blur.
TEST_F(VmLabHid, ShuttleXpressJogAcrossAReplug) {
  const nlohmann::json b = dump("dump-2-spacemouse_wireless.json"), a = dump("dump-3-shuttlexpress_unplug.json");
  expect_found_and_replugged("shuttlexpress_unplug", b, a, "shuttle");
  EXPECT_NE(control(a, "material.0.blur"), control(b, "material.0.blur")) << a["controls"].dump();
  EXPECT_GT(control(a, "aperture"), control(b, "aperture"));  // the ring, held at +7 for 0.2 s
}

// Surface Dial on the Bluetooth bus: 15 steps of +5 degrees (10 before the unplug, 5 after) at 0.02 mm per
// degree open the aperture by exactly 1.5 mm: no report lost or counted twice across the replug.
TEST_F(VmLabHid, SurfaceDialOnBluetooth) {
  const nlohmann::json b = dump("dump-3-shuttlexpress_unplug.json"), a = dump("dump-4-surface_dial_bt.json");
  expect_found_and_replugged("surface_dial_bt", b, a, "Surface Dial");
  EXPECT_NEAR(control(a, "aperture") - control(b, "aperture"), 1.5, 1e-3) << a["controls"].dump();
}

// A knob box nobody told the kiosk about except through its descriptor (knob_box_example.toml): dial +3 x 5
// before and +2 x 3 after the replug at 0.5 mm per step = 10.5 mm of in-focus half range; three volume-up presses
// = 3 steps of focus distance.
TEST_F(VmLabHid, KnobBoxMappedByItsDescriptor) {
  const nlohmann::json b = dump("dump-4-surface_dial_bt.json"), a = dump("dump-5-knob_box.json");
  expect_found_and_replugged("knob_box", b, a, "knob box");
  EXPECT_NEAR(control(a, "focus_half_range") - control(b, "focus_half_range"), 10.5, 1e-3) << a["controls"].dump();
  EXPECT_NEAR(control(a, "focus_distance") - control(b, "focus_distance"), 3.0, 1e-3) << a["controls"].dump();
}

}  // namespace
}  // namespace fdvr::vmlab
