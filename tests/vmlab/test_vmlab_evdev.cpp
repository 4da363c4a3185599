// evdev devices through the kernel: a PowerMate and a keyboard-style foot switch made by uinput (vmlab-uinput),
// opened, grabbed and (PowerMate) lit by the running kiosk with the shipped bindings, each unplugged and plugged
// back (guest/evdev.sh, one boot).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "guest_suite.h"

namespace fdvr::vmlab {
namespace {

class VmLabEvdev : public GuestSuite<VmLabEvdev> {
 public:
  static GuestSpec guest() { return {"evdev", "evdev.sh", 480, {}, "320x200"}; }

 protected:
  // vmlab-uinput's line for segment `s`.
  static std::string segment(const std::string& out, int s) {
    std::istringstream in(text(out));
    std::string line;
    while (std::getline(in, line))
      if (field(line, "segment") == std::to_string(s)) return line;
    return "";
  }
};

TEST_F(VmLabEvdev, KioskRan) { EXPECT_EQ(text("kiosk.rc"), "0\n") << text("kiosk.log"); }

// Eight slow counts before the unplug, four after: focus distance moves by 0.5 mm a count times the
// acceleration gain (1 + 0.02 counts/s, at most 6), both times; the button after the replug locks focus.
TEST_F(VmLabEvdev, PowerMateDialAndButtonAcrossAReplug) {
  // dump-powermate-1: after the first segment, once the replugged knob is connected again.
  const nlohmann::json d0 = dump("dump-pedal-2.json"), d1 = dump("dump-powermate-1.json"),
                       d2 = dump("dump-powermate-2.json");
  EXPECT_EQ(text("powermate.rc"), "0\n") << text("powermate.err");
  const double first = control(d1, "focus_distance") - control(d0, "focus_distance");
  const double second = control(d2, "focus_distance") - control(d1, "focus_distance");
  EXPECT_GE(first, 8 * 0.5) << d1["controls"].dump();
  EXPECT_LE(first, 8 * 0.5 * 6);
  EXPECT_GE(second, 4 * 0.5) << d2["controls"].dump();
  EXPECT_LE(second, 4 * 0.5 * 6);
  EXPECT_EQ(control(d1, "focus.lock"), 0.0);
  EXPECT_EQ(control(d2, "focus.lock"), 1.0);
  EXPECT_EQ(device(d1, "PowerMate").value("connects", 0), 2) << d1["devices"].dump();
  EXPECT_EQ(device(d1, "PowerMate").value("state", ""), "connected");
  EXPECT_EQ(device(d2, "PowerMate").value("connects", 0), 2) << d2["devices"].dump();
  EXPECT_EQ(device(d2, "PowerMate").value("driver", ""), "evdev");
}

// The kiosk writes MSC_PULSELED on every connection (brightness 0x80 in the low byte); uinput hands the write
// back to the device's owner, as the powermate driver would pass it to the knob.
TEST_F(VmLabEvdev, PowerMateLedWriteArrivesOnEveryConnection) {
  for (int s : {1, 2}) {
    const std::string line = segment("powermate.out", s);
    ASSERT_FALSE(line.empty()) << text("powermate.out") << text("powermate.err");
    const std::string led = field(line, "led");
    ASSERT_NE(led, "none") << line;
    EXPECT_EQ(std::stol(led.substr(0, led.find(','))) & 0xff, 0x80) << line;
  }
}

// EVIOCGRAB: while the kiosk has them, neither device's events reach another reader of the same node; the
// control run before the kiosk started shows that reader does get the pedal's keys otherwise.
TEST_F(VmLabEvdev, GrabbedDevicesReachNobodyElse) {
  const std::string control_line = segment("pedal-control.out", 1);
  EXPECT_EQ(field(control_line, "seen_by_other_reader"), "2") << control_line << text("pedal-control.err");
  for (const char* out : {"powermate.out", "pedal.out"})
    for (int s : {1, 2}) {
      const std::string line = segment(out, s);
      ASSERT_FALSE(line.empty()) << out << ": " << text(out);
      EXPECT_EQ(field(line, "seen_by_other_reader"), "0") << out << ": " << line;
    }
}

// The foot switch's "a" toggles the focus sweep: on after the first tap, off after the tap following the
// replug (the pedal plays before the PowerMate, whose button locks the focus: a locked focus ignores the sweep).
TEST_F(VmLabEvdev, FootSwitchTogglesTheSweepAcrossAReplug) {
  const nlohmann::json d0 = dump("dump-0-start.json"), d1 = dump("dump-pedal-1.json"),
                       d2 = dump("dump-pedal-2.json");
  EXPECT_EQ(text("pedal.rc"), "0\n") << text("pedal.err");
  EXPECT_EQ(control(d0, "focus.sweep"), 0.0);
  EXPECT_EQ(control(d1, "focus.sweep"), 1.0) << d1["controls"].dump();
  EXPECT_EQ(control(d2, "focus.sweep"), 0.0) << d2["controls"].dump();
  EXPECT_EQ(device(d2, "foot switch (evdev)").value("connects", 0), 2) << d2["devices"].dump();
}

}  // namespace
}  // namespace fdvr::vmlab
