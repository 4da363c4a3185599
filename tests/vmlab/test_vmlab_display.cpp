// The kiosk on a real kernel's KMS (virtio-gpu in the lab's guest) and its hold on the console: one boot for the
// group (guest/display.sh), then each test checks one property from what the run recorded.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <regex>

#include "rgb_image.h"
#include "guest_suite.h"

namespace fdvr::vmlab {
namespace {

class VmLabDisplay : public GuestSuite<VmLabDisplay> {
 public:
  static GuestSpec guest() { return {"display", "display.sh", 420, {}}; }

 protected:
  // The framebuffer on the primary plane, from the DRM debugfs state ("fb=N" under plane-0).
  static std::string primary_fb(const std::string& state) {
    std::smatch m;
    static const std::regex re(R"(plane\[\d+\]: plane-0\s*\n\s*crtc=\S+\s*\n\s*fb=(\d+))");
    return std::regex_search(state, m, re) ? m[1].str() : "";
  }
};

TEST_F(VmLabDisplay, KioskRunsOnVirtioGpuThroughKms) {
  EXPECT_EQ(text("kiosk.rc"), "0\n") << text("kiosk.log");
  EXPECT_TRUE(exists(out("converged"))) << "the view never converged; kiosk log:\n" << text("kiosk.log");
  const nlohmann::json j = dump("kiosk-state.json");
  ASSERT_FALSE(j.empty()) << text("kiosk.log");
  EXPECT_NE(j["display"].get<std::string>().find("kms /dev/dri/card0 Virtual-1 640x400"), std::string::npos)
      << j["display"];
  EXPECT_EQ(j["backend"], "cpu");
  EXPECT_TRUE(j["converged"].get<bool>());
}

// Every present after the first (a modeset) is a page flip, and every flip queued completed (its vblank event
// arrived): the kiosk never waits on a flip that the kernel dropped.
TEST_F(VmLabDisplay, PageFlipsComplete) {
  const nlohmann::json j = dump("kiosk-state.json");
  ASSERT_TRUE(j.contains("display_stats")) << j.dump();
  const nlohmann::json& s = j["display_stats"];
  const long frames = j["frames"].get<long>();
  EXPECT_GE(frames, 2);
  EXPECT_EQ(s["presents"].get<long>(), frames);
  EXPECT_EQ(s["modesets"].get<long>(), 1);
  EXPECT_EQ(s["flips_queued"].get<long>(), frames - 1);
  EXPECT_EQ(s["flips_completed"].get<long>(), s["flips_queued"].get<long>());
}

// What QEMU scans out is what the kiosk drew: its own framebuffer read-back (frame + HUD) within 2 levels per
// channel on all but 0.1% of the pixels (both are 8-bit copies of one buffer; the tolerance only allows for a
// format conversion). The picture is not blank and not the console.
TEST_F(VmLabDisplay, ScreendumpMatchesTheKiosksOwnFrameWithHud) {
  const Rgb8 screen = read_ppm(out("kiosk-screen.ppm"));
  const Rgb8 shot = read_png_rgb(out("kiosk-shot.png"));
  const Rgb8 console = read_ppm(out("console-before.ppm"));
  ASSERT_EQ(screen.width, 640);
  ASSERT_EQ(screen.height, 400);
  ASSERT_EQ(shot.width, screen.width);
  ASSERT_EQ(shot.height, screen.height);
  const Difference d = compare(screen, shot, 2);
  RecordProperty("screendump_vs_screenshot", "mean " + std::to_string(d.mean_abs) + " max " + std::to_string(d.max_abs));
  std::printf("screendump vs screenshot: mean |d| %.4f, max |d| %d, %.4f%% of pixels over 2 levels\n", d.mean_abs,
              d.max_abs, 100.0 * d.fraction_over);
  EXPECT_LE(d.fraction_over, 0.001) << "mean " << d.mean_abs << " max " << d.max_abs;
  EXPECT_LE(d.mean_abs, 0.5);
  EXPECT_GT(luminance_stddev(screen), 10.0) << "a flat screen: nothing was drawn";
  // The phantom and the HUD cover about an eighth of the screen, the rest is black in both.
  EXPECT_GT(compare(screen, console, 16).fraction_over, 0.05) << "the screen still shows the console";
}

// While the kiosk runs its VT's keyboard is off and the console is in graphics mode; afterwards both are as they
// were, and the CRTC scans out the console's framebuffer again.
TEST_F(VmLabDisplay, ConsoleModeIsRestoredOnExit) {
  const std::string before = text("vt.before"), during = text("vt.during"), after = text("vt.after");
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(field(before, "kdmode"), "0");    // KD_TEXT
  EXPECT_NE(field(before, "kbmode"), "4");
  EXPECT_EQ(field(during, "kbmode"), "4");    // K_OFF
  EXPECT_EQ(field(during, "kdmode"), "1");    // KD_GRAPHICS
  EXPECT_EQ(after, before);
  const std::string fb_before = primary_fb(text("drm.before")), fb_during = primary_fb(text("drm.during")),
                    fb_after = primary_fb(text("drm.after"));
  ASSERT_FALSE(fb_before.empty()) << text("drm.before");
  EXPECT_NE(fb_during, fb_before);
  EXPECT_EQ(fb_after, fb_before);
  // The console's picture is back (the text written to tty1 before the kiosk started; a blinking cursor may
  // differ).
  const Rgb8 c0 = read_ppm(out("console-before.ppm")), c1 = read_ppm(out("console-after.ppm"));
  EXPECT_GT(fraction_brighter(c0, 100), 0.001) << "no console text to compare";
  EXPECT_LE(compare(c0, c1, 16).fraction_over, 0.002);
}

// Ctrl+Alt+F2 and typing while the kiosk runs: the VT stays, no key reaches tty1's or tty2's reader. The control
// after the kiosk has gone: the same kind of keys reach tty1, and Ctrl+Alt+F2 switches to VT 2 (so the test
// would see a console that the kiosk failed to lock).
TEST_F(VmLabDisplay, ConsoleKeysReachNoGettyWhileTheKioskRuns) {
  EXPECT_EQ(field(text("vt.after-keys"), "active"), "1");
  EXPECT_EQ(text("tty1.keys"), "xy\n") << "typed during the kiosk: abc<ret>; after it: xy<ret>";
  EXPECT_EQ(text("tty2.keys"), "");
  EXPECT_EQ(field(text("vt.control"), "active"), "2");
}

}  // namespace
}  // namespace fdvr::vmlab
