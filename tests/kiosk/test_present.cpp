// The two ways a frame reaches the screen (app/kiosk/frame_transfer.h): upload (read_image + glTexSubImage2D,
// any backend, run in CI) and zero-copy (CUDA-GL interop, run where a CUDA device and NVIDIA's EGL are).
// Both are checked against the frame the kiosk saves from the host image: the framebuffer without HUD must
// show exactly those bytes (1:1 texels), and the two paths must show the same picture.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>

#include "child_process.h"
#include "kernels/renderer.h"
#include "platform/image/image_io.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

const std::string kBin = FOCUSDVR_KIOSK_BIN;

struct KioskRun {
  int rc = 0;
  std::string log, present, display;
  Image screen, frame;
};

// Four frames of a still view (accumulated: the zero-copy kernel applies the 1/frames scale), no HUD.
KioskRun run_kiosk(const std::string& dir, const std::string& backend, const std::string& present) {
  const std::string tag = backend + "-" + present;
  mkdir((dir + "/" + tag).c_str(), 0755);
  Child k = spawn({kBin, "--display", "headless", "--size", "160x120", "--backend", backend, "--present", present,
                   "--no-hud", "--max-frames", "4", "--screenshot", dir + "/" + tag + ".png", "--frames-out",
                   dir + "/" + tag, "--dump-state", dir + "/" + tag + ".json", "--snapshot-dir", dir, "--set",
                   "volume.phantom_size=48", "--set", "lens.aperture_mm=20"},
                  dir + "/" + tag + ".txt");
  KioskRun r;
  r.rc = wait_for(k, 300);
  r.log = read_file(dir + "/" + tag + ".txt");
  if (r.rc != 0) return r;
  auto j = nlohmann::json::parse(read_file(dir + "/" + tag + ".json"));
  r.present = j["present"].get<std::string>();
  r.display = j["display"].get<std::string>();
  r.screen = read_png(dir + "/" + tag + ".png");
  r.frame = read_png(dir + "/" + tag + "/frame_00003.png");
  return r;
}

float worst_difference(const Image& a, const Image& b) {
  float worst = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    worst = std::max({worst, std::fabs(a.pixels[i].x - b.pixels[i].x), std::fabs(a.pixels[i].y - b.pixels[i].y),
                      std::fabs(a.pixels[i].z - b.pixels[i].z)});
  return worst;
}

int lit_pixels(const Image& a) {
  int n = 0;
  for (const Vec4& c : a.pixels) n += c.x + c.y + c.z > 0.3f;
  return n;
}

bool no_headless_egl(const KioskRun& r) { return r.rc == 1 && r.log.find("headless display:") != std::string::npos; }

TEST(KioskPresent, UploadShowsTheSavedFrameAndZeroCopyIsRefusedOnTheCpuBackend) {
  const std::string dir = temp_dir("present-cpu");
  KioskRun up = run_kiosk(dir, "cpu", "upload");
  if (no_headless_egl(up)) GTEST_SKIP() << "no headless EGL here: " << up.log;
  ASSERT_EQ(up.rc, 0) << up.log;
  EXPECT_EQ(up.present.rfind("upload", 0), 0u) << up.present;
  ASSERT_EQ(up.screen.width, 160);
  ASSERT_EQ(up.frame.width, 160);
  EXPECT_GT(lit_pixels(up.frame), 200) << "the phantom should cover part of the view";
  EXPECT_LE(worst_difference(up.screen, up.frame), 1.f / 255.f) << "the screen is not the rendered frame";

  // An explicit zero-copy that cannot work stops with the reason instead of measuring the upload path.
  KioskRun zc = run_kiosk(dir, "cpu", "zero-copy");
  EXPECT_EQ(zc.rc, 1) << zc.log;
  EXPECT_NE(zc.log.find("--present zero-copy:"), std::string::npos) << zc.log;
}

TEST(KioskPresent, ZeroCopyShowsTheSameBytesAsTheHostImageAndTheUploadPath) {
  std::string why;
  if (!cuda_backend_available(&why)) GTEST_SKIP() << "no CUDA device: " << why;
  const std::string dir = temp_dir("present-cuda");
  KioskRun zc = run_kiosk(dir, "cuda", "zero-copy");
  if (no_headless_egl(zc)) GTEST_SKIP() << "no headless EGL here: " << zc.log;
  if (zc.rc != 0 && zc.log.find("cudaGraphicsGLRegisterImage") != std::string::npos &&
      zc.log.find("NVIDIA") == std::string::npos)
    GTEST_SKIP() << "the headless EGL display is not NVIDIA's, so CUDA cannot share its textures: " << zc.log;
  ASSERT_EQ(zc.rc, 0) << zc.log;
  EXPECT_EQ(zc.present.rfind("zero-copy", 0), 0u) << zc.present;
  KioskRun up = run_kiosk(dir, "cuda", "upload");
  ASSERT_EQ(up.rc, 0) << up.log;
  EXPECT_EQ(up.present.rfind("upload", 0), 0u) << up.present;
  ASSERT_EQ(zc.screen.width, 160);
  ASSERT_EQ(zc.frame.width, 160);
  EXPECT_GT(lit_pixels(zc.frame), 200);
  // The kernel's conversion (sum times 1/frames, clamped, rounded) against the host's (mean, then to_u8).
  EXPECT_LE(worst_difference(zc.screen, zc.frame), 1.f / 255.f) << "zero-copy texture differs from the host image";
  EXPECT_LE(worst_difference(zc.screen, up.screen), 1.f / 255.f) << "zero-copy and upload show different pictures";
  std::printf("zero-copy on %s\n", zc.display.c_str());
}

}  // namespace
}  // namespace fdvr
