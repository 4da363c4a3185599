// "Focus along" end to end: the kiosk (study author mode, whose crosshair the script can place) picks the oblique
// vessel at two points and tilts the plane of focus through them: the same plane the test fits itself from the
// renderer's own picks (kernels/pick.h, kernels/focal_plane.h) for the same view.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "app/kiosk/controls.h"
#include "app/kiosk/study_layout.h"
#include "app/kiosk/view_state.h"
#include "app/scene/phantoms.h"
#include "app/scene/scene_build.h"
#include "child_process.h"
#include "kernels/focal_plane.h"
#include "kernels/pick.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

TEST(FocusAlongHeadless, TwoPicksTiltThePlaneThroughBoth) {
  const std::string dir = temp_dir("focus-along");
  const std::vector<std::string> sets = {"volume.source=\"phantom:oblique-vessel\"", "volume.phantom_size=64",
                                         "camera.distance=420", "lens.aperture_mm=40"};
  Scene scene = parse_scene_text(apply_overrides("", sets), "<built-in>");
  Volume v = load_scene_volume(scene);
  // The author mode renders the case into the study's image region of the 160x120 window (study_layout.h), and
  // its crosshair is in that region's coordinates.
  const int window_w = 160, window_h = 120;
  const PixelRect region = study_layout(window_w, window_h, 1.0).image;
  const int W = int(region.width()), H = int(region.height());
  KioskView view(scene, v, W, H);
  ControlRegistry c;
  view.configure(c);
  const Scene now = view.scene_for(c, W, H);
  const RenderParams p = build_render_params(now, v);
  const TransferTable tf = build_transfer_table(now, v);
  CpuSampler sampler{v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
  const std::vector<Landmark> ends = phantom_landmarks("oblique-vessel");
  std::string script;
  Vec3 picked[2];
  for (int i = 0; i < 2; ++i) {
    const Vec3 q = ends[0].position + (ends[1].position - ends[0].position) * (i == 0 ? 0.2f : 0.8f);
    const Vec3 d = q - p.camera.position;
    const float z = dot(d, p.camera.forward);
    // The pixel centre the vessel's centre line projects into, as the crosshair (0..1 of the image).
    const int px = int(dot(d, p.camera.right) / z / p.camera.pixel_pitch + 0.5f * W);
    const int py = int(0.5f * H - dot(d, p.camera.up) / z / p.camera.pixel_pitch);
    ASSERT_TRUE(first_hit_point(p, sampler, tf.view(), float(px), float(py), &picked[i])) << "pick " << i;
    script += "+0 study.pointer_u set " + std::to_string((px + 0.5) / W) + "\n+0 study.pointer_v set " +
              std::to_string((py + 0.5) / H) + "\n+0 focus.along trigger\n";
  }
  const FocalPlaneFit want = fit_focal_plane(p.camera, picked[0], picked[1]);
  ASSERT_TRUE(want.through_both) << want.problem;
  ASSERT_GT(std::fabs(want.tilt_y_deg), 10.f) << "the vessel runs obliquely in depth";
  std::ofstream(dir + "/empty.toml") << "[study]\nname = \"along\"\nformat = 1\n";
  std::ofstream(dir + "/k.toml") << "[render]\nrefine_frames = 2\n";
  std::ofstream(dir + "/along.script") << script << "converged snapshot trigger\n";
  std::vector<std::string> args = {FOCUSDVR_KIOSK_BIN, "--config", dir + "/k.toml", "--study", dir + "/empty.toml",
                                   "--author", "--display", "headless", "--size", std::to_string(window_w) + "x" + std::to_string(window_h),
                                   "--snapshot-dir", dir, "--script", dir + "/along.script", "--dump-state",
                                   dir + "/state.json"};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  Child k = spawn(args, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  if (rc == 1 && read_file(dir + "/log.txt").find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here: " << read_file(dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const auto state = nlohmann::json::parse(read_file(dir + "/state.json"));
  const auto& ctl = state["controls"];
  EXPECT_NEAR(ctl["focus_distance"].get<double>(), want.focus_mm, 1e-2) << read_file(dir + "/log.txt");
  EXPECT_NEAR(ctl["focus.tilt_x"].get<double>(), want.tilt_x_deg, 1e-3);
  EXPECT_NEAR(ctl["focus.tilt_y"].get<double>(), want.tilt_y_deg, 1e-3);
}

}  // namespace
}  // namespace fdvr
