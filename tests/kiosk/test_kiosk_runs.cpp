// End-to-end: the real focusdvr binary, headless through Mesa's surfaceless EGL (or the window backend
// under Xvfb), driven by scripts; the saved frames and state files are checked.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "app/kiosk/first_run_scene.h"
#include "app/kiosk/state_file.h"
#include "app/kiosk/view_state.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "child_process.h"
#include "kernels/pick.h"
#include "platform/image/image_io.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

const std::string kBin = FOCUSDVR_KIOSK_BIN;
const std::vector<std::string> kSmall = {"volume.phantom_size=64", "lens.n_max=10", "quality.early_termination=0.5"};

std::vector<std::string> base_args(const std::string& dir) {
  std::vector<std::string> a = {kBin, "--display", "headless", "--size", "128x96", "--snapshot-dir", dir};
  for (const std::string& s : kSmall) a.insert(a.end(), {"--set", s});
  return a;
}

// Skips the test when this machine has no headless EGL at all (the kiosk says so and exits 1).
#define SKIP_WITHOUT_EGL(rc, log)                                                                     \
  if ((rc) == 1 && read_file(log).find("headless display:") != std::string::npos)                    \
    GTEST_SKIP() << "no headless EGL here (Mesa surfaceless or device platform): " << read_file(log);

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

int count_differences(const Image& a, const Image& b) {
  int n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    n += a.pixels[i].x != b.pixels[i].x || a.pixels[i].y != b.pixels[i].y || a.pixels[i].z != b.pixels[i].z;
  return n;
}

TEST(KioskHeadless, FocusMoveChangesOnlyPixelsWhoseRaysLeaveTheBandAndCameraMoveChangesMore) {
  const std::string dir = temp_dir("focus");
  // The test's own view of the scene, to choose a focus band and to predict which pixels may change.
  Scene scene = parse_scene_text(apply_overrides(first_run_scene_text(), kSmall), "<built-in>");
  Volume v = load_scene_volume(scene);
  KioskView view(scene, v, 128, 96);
  ControlRegistry c;
  view.configure(c);
  c.set("aperture", 100);
  for (size_t i = 0; i < c.material_names().size(); ++i) c.set("material." + std::to_string(i) + ".blur", 1);
  RenderParams p = build_render_params(view.scene_for(c, 128, 96), v);
  TransferTable tf = build_transfer_table(view.scene_for(c, 128, 96), v);
  const DepthRange dr = volume_depth_range(p.camera, v);
  float first_entry = 1e30f;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) {
      Ray r = setup_ray(p, x, y, true);
      if (r.t1 > r.t0) first_entry = std::min(first_entry, r.t0 * r.cos_theta);
    }
  // Band 1 starts just before every ray's entry; the focus then moves towards the camera by a quarter band.
  const float h = 0.3f * (dr.far_mm - dr.near_mm), L1 = first_entry - 1.f + h, L2 = L1 - 0.25f * h;

  const std::string script = dir + "/focus.script";
  write(script,
        "0 material.0.blur set 1\n0 material.1.blur set 1\n0 material.2.blur set 1\n"
        "converged snapshot trigger\n"
        "+0 focus_distance add " + std::to_string(L2 - L1) + "\n"
        "converged snapshot trigger\n"
        "+0 camera.yaw add 25\n"
        "converged snapshot trigger\n");
  std::vector<std::string> args = base_args(dir);
  for (const std::string& s : {std::string("lens.aperture_mm=100"), "lens.focus_mm=" + std::to_string(L1), "lens.half_range_mm=" + std::to_string(h)})
    args.insert(args.end(), {"--set", s});
  args.insert(args.end(), {"--script", script, "--dump-state", dir + "/state.json", "--frames-out", dir});
  Child k = spawn(args, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  ASSERT_TRUE(file_exists(dir + "/focusdvr-headless.png"));  // headless without --max-frames ends by itself
  ASSERT_TRUE(file_exists(dir + "/frame_00000.png"));        // every presented frame was saved
  Image before = read_png(dir + "/snapshot_000.png"), after = read_png(dir + "/snapshot_001.png"),
        moved = read_png(dir + "/snapshot_002.png");
  ASSERT_EQ(before.width, 128);
  ASSERT_EQ(before.height, 96);
  auto state = nlohmann::json::parse(read_file(dir + "/state.json"));
  EXPECT_NEAR(state["controls"]["focus_distance"].get<double>(), L2, 1e-3);

  // A pixel cannot change when every sample its ray takes (from the entry into the blur-margin box to
  // early termination, with two steps of slack for the jittered start) lies in both in-focus bands: those
  // samples are sharp (blur level 1) under both lenses, so the same frames give the same bytes.
  CpuSampler sampler{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  const float lo = std::max(L1, L2) - h + 0.5f, hi = std::min(L1, L2) + h - 0.5f;
  int fixed = 0, fixed_inside = 0, fixed_changed = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) {
      Ray r = setup_ray(p, x, y, true);
      bool must_stay = !(r.t1 > r.t0);
      if (!must_stay) {
        float stop = first_hit_depth(p, sampler, tf.view(), x + 0.5f, y + 0.5f, p.early_termination);
        stop = stop < 0 ? r.t1 * r.cos_theta : stop + 2.f * p.step_mm;
        must_stay = r.t0 * r.cos_theta >= lo && stop <= hi;
      }
      if (!must_stay) continue;
      ++fixed;
      fixed_inside += r.t1 > r.t0;
      const Vec4 &a = before.at(x, y), &b = after.at(x, y);
      if (a.x != b.x || a.y != b.y || a.z != b.z) ++fixed_changed;
    }
  const int focus_changed = count_differences(before, after), camera_changed = count_differences(after, moved);
  EXPECT_GE(fixed_inside, 100) << "too few rays through the volume stay in both bands: the test would prove little";
  EXPECT_GE(fixed, 200);
  EXPECT_EQ(fixed_changed, 0) << "pixels changed although all their samples stayed in focus";
  EXPECT_GE(focus_changed, 100) << "moving the focus changed (almost) nothing";
  EXPECT_GT(camera_changed, focus_changed) << "an orbit should change more than a focus move";
  std::printf("pixels that must stay: %d (%d through the volume); changed by the focus move: %d, by the orbit: %d of %d\n",
              fixed, fixed_inside, focus_changed, camera_changed, 128 * 96);
}

// A frame cap is a cap, not a wait: with --script the headless kiosk ends once the script has played and the view
// has converged, far below --frames; --save-frames makes its folder (with parents).
TEST(KioskHeadless, ScriptRunExitsWhenConvergedWhateverTheFrameCapAndSaveFramesMakesItsFolder) {
  const std::string dir = temp_dir("script_exit");
  write(dir + "/k.toml", "[render]\nrefine_frames = 4\n");
  write(dir + "/s.script", "0 camera.yaw add 10\nconverged snapshot trigger\n");
  std::vector<std::string> a = base_args(dir);
  const std::string frames = dir + "/not/yet/there";
  a.insert(a.end(), {"--config", dir + "/k.toml", "--script", dir + "/s.script", "--frames", "100000", "--save-frames",
                     frames, "--dump-state", dir + "/state.json"});
  Child k = spawn(a, dir + "/log.txt");
  const int rc = wait_for(k, 240);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  auto state = nlohmann::json::parse(read_file(dir + "/state.json"));
  EXPECT_TRUE(state["converged"].get<bool>());
  const long n = state["frames"].get<long>();
  EXPECT_GE(n, 4);
  EXPECT_LT(n, 1000);
  EXPECT_TRUE(file_exists(dir + "/snapshot_000.png"));
  EXPECT_TRUE(file_exists(frames + "/frame_00000.png"));
  char last[64];
  std::snprintf(last, sizeof last, "/frame_%05ld.png", n - 1);
  EXPECT_TRUE(file_exists(frames + last));
  // A path that cannot be a folder is refused with its name, before any display opens.
  write(dir + "/a_file", "x");
  std::vector<std::string> b = base_args(dir);
  b.insert(b.end(), {"--save-frames", dir + "/a_file", "--max-frames", "1"});
  Child k2 = spawn(b, dir + "/log2.txt");
  EXPECT_EQ(wait_for(k2, 60), 2);
  EXPECT_NE(read_file(dir + "/log2.txt").find("a_file: cannot create the folder"), std::string::npos)
      << read_file(dir + "/log2.txt");
}

TEST(KioskHeadless, BadConfigExitsWithTheKeyNamed) {
  const std::string dir = temp_dir("badcfg");
  write(dir + "/k.toml", "[display]\nmode = \"headless\"\n[render]\ntarget_frame_ms = 0\n");
  Child k = spawn({kBin, "--config", dir + "/k.toml"}, dir + "/log.txt");
  EXPECT_EQ(wait_for(k, 60), 2);
  EXPECT_NE(read_file(dir + "/log.txt").find("render.target_frame_ms"), std::string::npos) << read_file(dir + "/log.txt");
  write(dir + "/k2.toml", "[display]\nmdoe = \"kms\"\n");
  Child k2 = spawn({kBin, "--config", dir + "/k2.toml"}, dir + "/log2.txt");
  EXPECT_EQ(wait_for(k2, 60), 2);
  EXPECT_NE(read_file(dir + "/log2.txt").find("display.mdoe"), std::string::npos) << read_file(dir + "/log2.txt");
}

// SIGHUP rereads the config file; what the command line set (here the state file) must survive the reload.
TEST(KioskHeadless, ReloadKeepsTheCommandLineSettings) {
  const std::string dir = temp_dir("reload");
  const std::string state = dir + "/state.toml";
  write(dir + "/kiosk.toml", "[render]\nrefine_frames = 8\n");
  write(dir + "/move.script", "0 camera.yaw set 10\n+4000 camera.yaw set 33\n");
  std::vector<std::string> a = base_args(dir);
  a.insert(a.end(), {"--config", dir + "/kiosk.toml", "--state-file", state, "--script", dir + "/move.script",
                     "--keep-running"});
  Child k = spawn(a, dir + "/log.txt");
  auto yaw_saved = [&](double want) {
    try {
      auto st = read_state(state);
      return st && st->controls.count("camera.yaw") && st->controls.at("camera.yaw") == want;
    } catch (const std::exception&) {
      return false;
    }
  };
  bool first = false, second = false;
  for (int i = 0; i < 1200 && !first; ++i) {  // running, with the first move saved: the reload comes now
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (waitpid(k.pid, nullptr, WNOHANG) == k.pid) break;
    first = yaw_saved(10);
  }
  if (!first) {
    const int rc = wait_for(k, 1);
    SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
    FAIL() << "state never saved: " << read_file(dir + "/log.txt");
  }
  kill(k.pid, SIGHUP);
  for (int i = 0; i < 1500 && !second; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    second = yaw_saved(33);
  }
  kill(k.pid, SIGTERM);
  EXPECT_EQ(wait_for(k, 60), 0);
  const std::string log = read_file(dir + "/log.txt");
  EXPECT_TRUE(second) << "after the reload the move to 33 was not saved: " << log;
  EXPECT_NE(log.find("SIGHUP: reloaded"), std::string::npos) << log;
  EXPECT_EQ(log.find("display settings change only at a restart"), std::string::npos) << log;
}

TEST(KioskHeadless, ViewIsRestoredAfterKill9) {
  const std::string dir = temp_dir("restore");
  const std::string state = dir + "/state.toml";
  write(dir + "/move.script", "0 camera.yaw set 40\n0 aperture set 6.5\n+100 camera.pitch set -12\n");
  std::vector<std::string> a = base_args(dir);
  a.insert(a.end(), {"--state-file", state, "--script", dir + "/move.script", "--keep-running"});
  Child k = spawn(a, dir + "/log1.txt");
  // Wait until the debounced state has reached the disk with the moved view, then kill without warning.
  bool saved = false;
  for (int i = 0; i < 1200 && !saved; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (waitpid(k.pid, nullptr, WNOHANG) == k.pid) break;
    try {
      auto s = read_state(state);
      saved = s && s->controls.count("camera.pitch") && s->controls.at("camera.pitch") == -12 &&
              s->controls.at("camera.yaw") == 40;
    } catch (const std::exception&) {  // never expected: the write is atomic
      ADD_FAILURE() << "a half-written state file was visible";
    }
  }
  if (!saved) {
    const int rc = wait_for(k, 1);
    SKIP_WITHOUT_EGL(rc, dir + "/log1.txt");
    FAIL() << "state never saved: " << read_file(dir + "/log1.txt");
  }
  kill(k.pid, SIGKILL);
  EXPECT_EQ(wait_for(k, 30), -SIGKILL);
  // Restart without the script: the view comes back from the state file.
  std::vector<std::string> b = base_args(dir);
  b.insert(b.end(), {"--state-file", state, "--max-frames", "1", "--dump-state", dir + "/after.json"});
  Child k2 = spawn(b, dir + "/log2.txt");
  ASSERT_EQ(wait_for(k2, 120), 0) << read_file(dir + "/log2.txt");
  auto j = nlohmann::json::parse(read_file(dir + "/after.json"));
  EXPECT_EQ(j["controls"]["camera.yaw"].get<double>(), 40);
  EXPECT_EQ(j["controls"]["camera.pitch"].get<double>(), -12);
  EXPECT_EQ(j["controls"]["aperture"].get<double>(), 6.5);
}

TEST(KioskWindow, RendersUnderXvfbWithHudOnlyInTheScreenshot) {
  const char* xvfb_paths[] = {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"};
  std::string xvfb;
  for (const char* p : xvfb_paths)
    if (file_exists(p)) xvfb = p;
  if (xvfb.empty()) GTEST_SKIP() << "Xvfb is not installed (apt-get install xvfb)";
  const std::string dir = temp_dir("window");
  int num = 90 + int(getpid() % 500);
  while (file_exists("/tmp/.X11-unix/X" + std::to_string(num))) ++num;
  const std::string disp = ":" + std::to_string(num);
  Child x = spawn({xvfb, disp, "-screen", "0", "800x600x24", "-nolisten", "tcp"}, dir + "/xvfb.txt");
  for (int i = 0; i < 200 && !file_exists("/tmp/.X11-unix/X" + std::to_string(num)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  if (!file_exists("/tmp/.X11-unix/X" + std::to_string(num))) {
    kill(x.pid, SIGTERM);
    wait_for(x, 10);
    GTEST_SKIP() << "Xvfb did not start: " << read_file(dir + "/xvfb.txt");
  }
  auto run = [&](bool hud, const std::string& tag) {
    std::vector<std::string> a = {kBin, "--display", "window", "--size", "640x480", "--max-frames", "6",
                                  "--screenshot", dir + "/" + tag + ".png", "--frames-out", dir + "/" + tag, "--set",
                                  "volume.phantom_size=48", "--set", "lens.aperture_mm=0"};  // no DoF: a cheap frame
    if (!hud) a.push_back("--no-hud");
    mkdir((dir + "/" + tag).c_str(), 0755);
    Child k = spawn(a, dir + "/" + tag + ".txt", {"DISPLAY=" + disp});
    return wait_for(k, 300);
  };
  const int rc_plain = run(false, "plain"), rc_hud = run(true, "hud");
  kill(x.pid, SIGTERM);
  wait_for(x, 10);
  ASSERT_EQ(rc_plain, 0) << read_file(dir + "/plain.txt");
  ASSERT_EQ(rc_hud, 0) << read_file(dir + "/hud.txt");
  EXPECT_NE(read_file(dir + "/hud.txt").find("display: window"), std::string::npos);
  Image plain = read_png(dir + "/plain.png"), hud = read_png(dir + "/hud.png"), frame = read_png(dir + "/plain/frame_00005.png");
  ASSERT_EQ(plain.width, 640);
  ASSERT_EQ(plain.height, 480);
  ASSERT_EQ(frame.width, 640);
  // Without the HUD the window shows exactly the rendered frame (1:1 texels, 8-bit both ways).
  float worst = 0;
  for (size_t i = 0; i < plain.pixels.size(); ++i)
    worst = std::max({worst, std::fabs(plain.pixels[i].x - frame.pixels[i].x), std::fabs(plain.pixels[i].y - frame.pixels[i].y)});
  EXPECT_LE(worst, 2.f / 255.f);
  // The image is not empty: the phantom covers part of the centre.
  int lit = 0;
  for (int y = 200; y < 280; ++y)
    for (int x = 280; x < 360; ++x) lit += plain.at(x, y).x > 0.2f;
  EXPECT_GT(lit, 100);
  // With the HUD, the top-left panel differs from the plain window; the saved frames never contain it.
  int hud_px = 0;
  for (int y = 10; y < 120; ++y)
    for (int x = 10; x < 250; ++x) hud_px += std::fabs(hud.at(x, y).x - plain.at(x, y).x) > 0.1f;
  EXPECT_GT(hud_px, 500);
  Image hud_frame = read_png(dir + "/hud/frame_00005.png");
  EXPECT_EQ(count_differences(hud_frame, frame), 0) << "the HUD leaked into saved frames";
}

}  // namespace
}  // namespace fdvr
