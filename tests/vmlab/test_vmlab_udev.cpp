// udev and permissions: the machine's own systemd-udevd manages the guest's /dev, the kiosk runs as an
// unprivileged service user and reaches its controls only through config/udev/70-focusdvr-controls.rules
// (guest/udev.sh, one boot).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <regex>
#include <sstream>

#include "guest_suite.h"

namespace fdvr::vmlab {
namespace {

class VmLabUdev : public GuestSuite<VmLabUdev> {
 public:
  static GuestSpec guest() { return {"udev", "udev.sh", 480, {}, "320x200"}; }

 protected:
  void SetUp() override {
    GuestSuite::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    ASSERT_EQ(text("udevd"), "running\n") << "systemd-udevd did not start (package udev): " << text("udevd.log");
  }
  // "node owner group mode" of the first node matching `prefix` in a perms file.
  static std::string perms(const std::string& file, const std::string& prefix) {
    std::istringstream in(text(file));
    std::string line;
    while (std::getline(in, line))
      if (line.rfind(prefix, 0) == 0) return line;
    return "";
  }
};

TEST_F(VmLabUdev, KioskRunsAsTheUnprivilegedServiceUser) {
  EXPECT_TRUE(std::regex_search(text("kiosk.uid"), std::regex(R"(^Uid:\s+990\s+990\s+990\s+990)"))) << text("kiosk.uid");
  EXPECT_EQ(text("kiosk.rc"), "0\n") << text("kiosk.log");
  EXPECT_NE(text("kiosk.log").find("display: kms /dev/dri/card0"), std::string::npos) << text("dri.perms");
}

// Without the rules the nodes are root's and the kiosk says, per device, what is wrong and what to do.
TEST_F(VmLabUdev, WithoutTheRulesTheKioskSaysWhy) {
  EXPECT_NE(perms("norules.perms", "/dev/hidraw").find(" root root 600"), std::string::npos) << text("norules.perms");
  const std::string log = text("kiosk-norules.log");
  EXPECT_TRUE(std::regex_search(log, std::regex(R"(device shuttle failed \(.*\) at /dev/hidraw\d+ \[shuttle\]: cannot open /dev/hidraw\d+ \(Permission denied\): install config/udev rules)")))
      << log;
  EXPECT_TRUE(std::regex_search(log, std::regex(R"(device PowerMate failed \(.*\) at /dev/input/event\d+ \[evdev\]: cannot open /dev/input/event\d+ \(Permission denied\): install config/udev rules)")))
      << log;
}

// With the rules, udev gives the nodes to group focusdvr (0660) as they appear, and the kiosk uses both devices
// across an unplug and replug.
TEST_F(VmLabUdev, WithTheRulesTheDevicesWorkAcrossAReplug) {
  EXPECT_NE(perms("shuttle.perms", "/dev/hidraw").find(" root focusdvr 660"), std::string::npos) << text("shuttle.perms");
  const nlohmann::json d0 = dump("dump-0.json"), d1 = dump("dump-1-shuttle.json"), d2 = dump("dump-2-powermate.json");
  EXPECT_EQ(device(d1, "shuttle").value("connects", 0), 2) << d1.dump();
  EXPECT_NE(control(d1, "material.0.blur"), control(d0, "material.0.blur"));
  EXPECT_EQ(device(d2, "PowerMate").value("connects", 0), 2) << d2.dump();
  EXPECT_GE(control(d2, "focus_distance") - control(d1, "focus_distance"), 12 * 0.5);
  // The PowerMate's event node (the last one made) has the rules' group as well.
  std::istringstream in(text("powermate.perms"));
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("/dev/input/event", 0) == 0) last = line;
  EXPECT_NE(last.find(" root focusdvr 660"), std::string::npos) << text("powermate.perms");
}

}  // namespace
}  // namespace fdvr::vmlab
