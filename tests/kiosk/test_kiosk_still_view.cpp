// A still view (converged, the loop idle) still shows what changes over it: hiding the HUD with H shows at
// once, without waiting for the next control change. End to end: the real binary, headless.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "child_process.h"
#include "platform/image/image_io.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

Image newest_png(const std::string& dir) {
  std::string last;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png" && e.path().string() > last) last = e.path().string();
  return last.empty() ? Image() : read_png(last);
}

int differing_pixels(const Image& a, const Image& b) {
  int n = 0;
  for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    n += std::fabs(a.pixels[i].x - b.pixels[i].x) + std::fabs(a.pixels[i].y - b.pixels[i].y) > 3.f / 255.f;
  return n;
}

TEST(KioskStillView, HidingTheHudShowsWithoutAControlChange) {
  const std::string dir = temp_dir("still-hud");
  std::filesystem::create_directories(dir + "/frames");
  // The view converges, then H: no control changes, so nothing is rendered again.
  std::ofstream(dir + "/s.script") << "converged hud.toggle trigger\n";
  Child k = spawn({FOCUSDVR_KIOSK_BIN, "--display", "headless", "--size", "320x240", "--backend", "cpu", "--set",
                   "volume.phantom_size=48", "--script", dir + "/s.script", "--snapshot-dir", dir, "--frames-out",
                   dir + "/frames", "--screenshot", dir + "/shot.png"},
                  dir + "/log.txt");
  const int rc = wait_for(k, 300);
  if (rc == 1 && read_file(dir + "/log.txt").find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here: " << read_file(dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const Image shot = read_png(dir + "/shot.png"), frame = newest_png(dir + "/frames");
  ASSERT_EQ(shot.width, frame.width);
  ASSERT_EQ(shot.height, frame.height);
  // The screenshot is what is on screen at the end: the HUD must be gone, the image alone left.
  EXPECT_EQ(differing_pixels(shot, frame), 0) << "the HUD hidden by H is still on screen";
}

}  // namespace
}  // namespace fdvr
