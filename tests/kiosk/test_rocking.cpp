// Rocking (motion parallax at full quality, app/kiosk/rocking.h): the camera turns about the focus point, the
// poses follow one sinusoidal cycle, the cache holds K RGBA8 frames; and end to end, the kiosk plays back K
// converged frames in a cycle, the still pose among them bit for bit the converged still view.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/kiosk/controls.h"
#include "app/kiosk/rocking.h"
#include "app/scene/scene_build.h"
#include "child_process.h"
#include "platform/image/image_io.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

Camera camera_of(const CameraSpec& spec) {
  Volume unit;
  unit.dims = {1, 1, 1};
  return build_camera(spec, unit, 64, 48);
}

TEST(Rocking, CameraTurnsAboutTheFocusPoint) {
  for (int axis : {0, 1}) {
    CameraSpec spec;
    spec.target = Vec3{10, -5, 20};
    spec.distance_mm = 600;
    spec.yaw_deg = 30;
    spec.pitch_deg = 15;
    const float L = 520;  // focus in front of the orbit target
    const Camera before = camera_of(spec);
    const Vec3 f = before.position + before.forward * L;
    CameraSpec rocked = spec;
    rock_camera(rocked, L, 4.0, axis);
    const Camera after = camera_of(rocked);
    const Vec3 f2 = after.position + after.forward * L;
    EXPECT_LT(length(f2 - f), 1e-3f) << "the focus point stays where it was, axis " << axis;
    EXPECT_NEAR(length(after.position - f), L, 1e-3f);
    const float turn = std::acos(std::clamp(dot(before.forward, after.forward), -1.f, 1.f)) * 180.f / 3.14159265f;
    // Pitch turns the view axis by the angle itself; yaw turns it about the head axis, at 15 degrees elevation.
    const float rad = 3.14159265f / 180.f;
    const float yaw_turn = 2.f * std::asin(std::cos(15.f * rad) * std::sin(2.f * rad)) / rad;
    EXPECT_NEAR(turn, axis == 1 ? 4.f : yaw_turn, 1e-2f);
  }
  CameraSpec spec;
  spec.target = Vec3{1, 2, 3};
  spec.distance_mm = 500;
  CameraSpec same = spec;
  rock_camera(same, 480, 0.0, 0);
  EXPECT_EQ(same.target->x, spec.target->x);  // pose 0 is the still view exactly
}

TEST(Rocking, PosesFollowOneCycleAndPlaybackKeepsTime) {
  RockSettings s;
  s.amplitude_deg = 3;
  s.period_s = 2;
  s.poses = 16;
  EXPECT_NEAR(rock_angle_deg(s, 0), -3.0, 1e-12);
  EXPECT_NEAR(rock_angle_deg(s, 15), 3.0, 1e-12);
  for (int k = 1; k < 16; ++k) EXPECT_GT(rock_angle_deg(s, k), rock_angle_deg(s, k - 1)) << "K distinct angles";
  EXPECT_EQ(rock_pose_at(s, 0.5), 15);  // a quarter period: the swing's end
  EXPECT_EQ(rock_pose_at(s, 1.5), 0);
  // Each pose is passed twice per cycle and shown for the same time (the ends half as long).
  std::vector<int> shown(16, 0);
  for (int i = 0; i < 64000; ++i) ++shown[size_t(rock_pose_at(s, 2.0 * (i + 0.5) / 64000))];
  for (int k = 1; k < 15; ++k) EXPECT_NEAR(shown[size_t(k)], 64000 / 15, 64000 / 15 * 0.02) << k;
  EXPECT_NEAR(shown[0], 64000 / 30, 64000 / 30 * 0.05);
  for (double t : {0.1, 0.77, 1.3}) EXPECT_EQ(rock_pose_at(s, t), rock_pose_at(s, t + 14.0)) << "the eighth cycle";
  s.poses = 5;
  EXPECT_EQ(rock_angle_deg(s, 2), 0.0);  // K odd: the middle pose is the still view
  EXPECT_EQ(rock_pose_at(s, 0.0), 2);
}

TEST(Rocking, CacheHoldsKFramesOfRgba8) {
  RockCache c;
  c.reset(16, 320, 180);
  EXPECT_FALSE(c.complete());
  EXPECT_EQ(c.next_missing(), 0);
  Image img(320, 180);
  for (Vec4& p : img.pixels) p = {0.25f, 0.5f, 1.5f, 1.f};
  for (int k = 0; k < 15; ++k) c.store(k, img);
  EXPECT_FALSE(c.complete());
  EXPECT_EQ(c.next_missing(), 15);
  c.store(15, img);
  c.store(3, Image(64, 64));  // a frame of another size is not taken
  EXPECT_TRUE(c.complete());
  EXPECT_EQ(c.bytes(), std::size_t(16) * 320 * 180 * 4);
  EXPECT_EQ(std::size_t(16) * 1920 * 1080 * 4, 132710400u);  // K = 16 at 1080p: the 132.7 MB rocking.h states
  EXPECT_EQ(c.frame(3)[0], 64);
  EXPECT_EQ(c.frame(3)[2], 255);  // clamped
  c.drop();
  EXPECT_EQ(c.bytes(), 0u);
  EXPECT_TRUE(c.matches(16, 320, 180));
  EXPECT_FALSE(c.matches(16, 1280, 720));
}

TEST(Rocking, AnyInputButTheRockingControlsStopsIt) {
  EXPECT_TRUE(stops_rocking("camera.yaw"));
  EXPECT_TRUE(stops_rocking("focus_distance"));
  EXPECT_TRUE(stops_rocking("focus.tilt_x"));
  EXPECT_FALSE(stops_rocking("camera.rock"));
  EXPECT_FALSE(stops_rocking("camera.rock_amplitude"));
  ControlRegistry c;
  configure_rock_controls(c, RockSettings{5.0, 3.0, 1, 16, 0.0});
  const RockSettings s = rock_settings(c, RockSettings{});
  EXPECT_EQ(s.amplitude_deg, 5.0);
  EXPECT_EQ(s.period_s, 3.0);
  EXPECT_EQ(s.axis, 1);
  EXPECT_EQ(format_value(*c.find("camera.rock_axis"), 1), "horizontal");
  // The tilt controls: degrees within the lens limits, and the focus lock holds them like the focus.
  EXPECT_EQ(c.find("focus.tilt_x")->max, 70);
  c.apply({"focus.lock", ControlChange::Trigger, 0, 1, "t"});
  EXPECT_TRUE(c.apply({"focus.tilt_y", ControlChange::Relative, 5, 2, "t"}).ignored);
}

// The player against a stand-in host that records what it is asked: each pose is rendered from its own rocked
// camera over `refine` frames (the first not accumulating), kept, and then shown by the swing's phase.
TEST(Rocking, PlayerFillsThePosesThenPlaysThemByPhase) {
  Scene base;
  base.camera.target = Vec3{0, 0, 0};
  base.camera.distance_mm = 500;
  base.camera.yaw_deg = 10;
  RockSettings s;
  s.poses = 5;
  s.amplitude_deg = 4;
  s.period_s = 2;
  float last_yaw = 0;
  int renders = 0, fresh = 0;
  std::vector<int> shown;
  RockHost host;
  host.scene = [&](int, int) { return base; };
  host.render = [&](const Scene& sc, std::uint32_t frame, bool accumulate) {
    last_yaw = sc.camera.yaw_deg;
    ++renders;
    fresh += !accumulate;
    EXPECT_EQ(accumulate, frame > 0);
  };
  host.read_image = [&](Image& out) {  // the image says which yaw it was rendered from
    out = Image(8, 4);
    for (Vec4& p : out.pixels) p = {(last_yaw - 10.f + 5.f) / 10.f, 0, 0, 1};
  };
  host.show = [&](const std::uint8_t* rgba, int, int) { shown.push_back(rgba[0]); };
  RockPlayer player;
  player.start(0);
  const std::int64_t s_ns = 1000000000;
  int steps = 0;
  while (!player.cache().complete() && steps < 100) player.step(host, s, 500.f, 3, 8, 4, s_ns * 0), ++steps;
  EXPECT_EQ(renders, 15);
  EXPECT_EQ(fresh, 5) << "one fresh start per pose";
  for (int k = 0; k < 5; ++k)
    EXPECT_EQ(player.cache().frame(k)[0], to_u8(float((rock_angle_deg(s, k) + 5.0) / 10.0))) << "pose " << k;
  // Playback: the middle pose at the start, the swing's end a quarter period later.
  EXPECT_TRUE(player.step(host, s, 500.f, 3, 8, 4, 0));
  EXPECT_FALSE(player.step(host, s, 500.f, 3, 8, 4, s_ns / 100)) << "the same pose is not presented twice";
  EXPECT_TRUE(player.step(host, s, 500.f, 3, 8, 4, s_ns / 2));
  ASSERT_EQ(shown.size(), 2u);
  EXPECT_EQ(shown[0], player.cache().frame(2)[0]);
  EXPECT_EQ(shown[1], player.cache().frame(4)[0]);
  player.drop();  // a control changed: the poses are rendered again
  EXPECT_EQ(player.cache().ready(), 0);
  player.step(host, s, 500.f, 3, 8, 4, s_ns);
  EXPECT_EQ(renders, 16);
  player.stop();
  EXPECT_EQ(player.cache().bytes(), 0u);
  EXPECT_FALSE(player.step(host, s, 500.f, 3, 8, 4, s_ns));
}

bool same_pixels(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return false;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    if (a.pixels[i].x != b.pixels[i].x || a.pixels[i].y != b.pixels[i].y || a.pixels[i].z != b.pixels[i].z) return false;
  return true;
}

TEST(RockingHeadless, PlaysBackKConvergedPosesInACycle) {
  const std::string dir = temp_dir("rocking");
  std::ofstream(dir + "/k.toml") << "[render]\nrefine_frames = 3\n[rocking]\namplitude_deg = 6.0\nperiod_s = 3.2\n"
                                    "poses = 5\n";
  std::ofstream(dir + "/rock.script") << "0 aperture set 30\nconverged snapshot trigger\n+0 camera.rock trigger\n";
  std::vector<std::string> args = {FOCUSDVR_KIOSK_BIN, "--config", dir + "/k.toml", "--display", "headless",
                                   "--size", "96x64", "--snapshot-dir", dir, "--no-hud", "--script", dir + "/rock.script",
                                   "--max-frames", "30", "--frames-out", dir, "--dump-state", dir + "/state.json"};
  for (const char* s : {"volume.phantom_size=48", "lens.n_max=10", "quality.early_termination=0.5"})
    args.insert(args.end(), {"--set", s});
  Child k = spawn(args, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  if (rc == 1 && read_file(dir + "/log.txt").find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here: " << read_file(dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  auto state = nlohmann::json::parse(read_file(dir + "/state.json"));
  ASSERT_TRUE(state["rocking"]["active"].get<bool>()) << state.dump();
  EXPECT_TRUE(state["rocking"]["complete"].get<bool>());
  EXPECT_EQ(state["rocking"]["bytes"].get<std::size_t>(), std::size_t(5) * 96 * 64 * 4);
  const long shown = state["rocking"]["presented"].get<long>(), total = state["frames"].get<long>();
  ASSERT_GE(shown, 12) << "a cycle shows 8 pose changes (2 3 4 3 2 1 0 1), and some more";
  std::vector<Image> rock;
  for (long i = total - shown; i < total; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%05ld.png", i);
    rock.push_back(read_png(dir + name));
  }
  for (size_t i = 0; i + 1 < rock.size(); ++i)
    EXPECT_FALSE(same_pixels(rock[i], rock[i + 1])) << "each frame shown is a new pose, frame " << i;
  std::vector<Image> distinct;
  for (const Image& f : rock)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const Image& d) { return same_pixels(d, f); }))
      distinct.push_back(f);
  EXPECT_EQ(distinct.size(), 5u) << "K poses, all of them distinct";
  // The middle pose (angle 0) is the still view, converged like it: the same bytes as the snapshot before.
  const Image still = read_png(dir + "/snapshot_000.png");
  EXPECT_EQ(std::count_if(distinct.begin(), distinct.end(), [&](const Image& d) { return same_pixels(d, still); }), 1);
  EXPECT_TRUE(same_pixels(rock[0], still)) << "playback starts in the middle of the swing";
}

}  // namespace
}  // namespace fdvr
