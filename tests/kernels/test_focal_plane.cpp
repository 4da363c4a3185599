// The tilted plane of focus (kernels/DESIGN.md): zero tilt is the thesis's lens bit for bit; the circle of
// confusion agrees with an independent construction of the light cone through the aperture; "focus along"
// fits planes through two points within the tilt limits; and on the oblique-vessel phantom the fitted plane
// keeps the vessel sharp along its length where the untilted lens keeps only a short piece sharp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "app/scene/phantoms.h"
#include "kernels/focal_plane.h"
#include "kernels/pick.h"
#include "render_helpers.h"

namespace fdvr {
namespace {

constexpr float kDeg = 3.14159265f / 180.f;

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Camera axis_camera(int w, int h, float fov_deg) {
  Camera c;
  c.position = {0, 0, 0};
  c.right = {1, 0, 0};
  c.up = {0, 1, 0};
  c.forward = {0, 0, 1};
  c.width = w;
  c.height = h;
  c.pixel_pitch = 2.f * std::tan(0.5f * fov_deg * kDeg) / float(w);
  return c;
}

TEST(FocalPlane, ZeroTiltIsTheThesisLensBitForBit) {
  const Camera cam = axis_camera(97, 61, 30.f);
  for (float aperture : {0.f, 12.5f, 40.f})
    for (float h : {0.f, 3.3f, 1e7f}) {
      LensParams lens;
      lens.aperture_mm = aperture;
      lens.focus_mm = 512.3f;
      lens.half_range_mm = h;
      lens.pixel_pitch = cam.pixel_pitch;
      set_focal_plane_tilt(lens, 0.f, 0.f);
      ASSERT_TRUE(same_bits(lens.tilt_slope_x, 0.f) && same_bits(lens.tilt_slope_y, 0.f));
      ASSERT_TRUE(same_bits(lens.band_scale, 1.f));
      const float special[] = {-1.f, 0.f, 1e-30f, 1.f, 512.29f, 512.3f, 512.31f, 1e30f, INFINITY, NAN};
      for (int py = 0; py < cam.height; ++py)
        for (int px = 0; px < cam.width; ++px) {
          const float k = focus_depth_scale(lens, cam, px, py);
          ASSERT_TRUE(same_bits(k, 1.f)) << px << "," << py;
          for (float Lp : special) {
            ASSERT_TRUE(same_bits(coc_pixels_tilted(lens, Lp, k), coc_pixels(lens, Lp)))
                << "Lp " << Lp;
            ASSERT_EQ(dof_blur_level(lens, Lp, k), dof_blur_level(lens, Lp));
          }
        }
      for (float Lp = 0.5f; Lp < 3000.f; Lp += 0.173f) {
        ASSERT_TRUE(same_bits(coc_pixels_tilted(lens, Lp, 1.f), coc_pixels(lens, Lp))) << "Lp " << Lp;
        ASSERT_EQ(dof_blur_level(lens, Lp, 1.f), dof_blur_level(lens, Lp));
      }
    }
  // Through the whole scene path too: explicit zero tilt keys render exactly what no keys render.
  const auto a = test::render_scene(test::kSmallAngio, {"effects.dof=\"stochastic\""});
  const auto b = test::render_scene(test::kSmallAngio,
                                    {"effects.dof=\"stochastic\"", "lens.tilt_x_deg=0.0", "lens.tilt_y_deg=0.0"});
  EXPECT_TRUE(test::bit_identical(a.image, b.image));
}

// The per-ray folded level (DepthBlur, what the rays use) against the circle of confusion computed step by step
// (coc_pixels_tilted, then blur_level_from_coc): the same level everywhere, except a sample whose circle lies
// within float rounding of a level boundary, which may take the neighbouring level.
TEST(FocalPlane, FoldedDepthBlurLevelIsTheCircleOfConfusionsLevel) {
  const Camera cam = axis_camera(640, 480, 40.f);
  uint32_t state = 12345u;
  auto uniform = [&](float lo, float hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * float(state >> 8) * (1.f / 16777216.f);
  };
  int differ = 0, total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    LensParams lens;
    lens.aperture_mm = uniform(0.5f, 300.f);
    lens.focus_mm = uniform(50.f, 2000.f);
    lens.half_range_mm = trial % 3 == 0 ? 0.f : uniform(0.f, 80.f);
    lens.blur_scale = uniform(0.25f, 4.f);
    lens.pixel_pitch = cam.pixel_pitch;
    lens.n_max = 2 + trial % 40;
    set_focal_plane_tilt(lens, trial % 2 ? uniform(-60.f, 60.f) : 0.f, trial % 4 == 1 ? uniform(-60.f, 60.f) : 0.f);
    const int px = int(uniform(0.f, 639.f)), py = int(uniform(0.f, 479.f));
    const float k = focus_depth_scale(lens, cam, px, py);
    const DepthBlur folded = DepthBlur::make(lens, k, lens.band_scale);
    for (int i = 0; i < 2000; ++i) {
      const float Lp = uniform(1.f, 4000.f);
      const float c = lens.blur_scale * coc_pixels_tilted(lens, Lp, k);
      const int want = blur_level_from_coc(coc_pixels_tilted(lens, Lp, k), lens.blur_scale, lens.n_max);
      const int got = folded.level(Lp);
      ++total;
      ASSERT_EQ(got, dof_blur_level(lens, Lp, k));
      if (got == want) continue;
      ++differ;
      // Boundaries: c = m - 1/2 between levels m and m + 1, c = n_max, and c = 0 (the band's edge).
      ASSERT_LE(std::abs(got - want), 1) << "Lp " << Lp << " c " << c;
      const double to_boundary = std::min({std::fabs(double(c) + 0.5 - std::round(double(c) + 0.5)),
                                           std::fabs(double(c) - double(lens.n_max)), std::fabs(double(c))});
      EXPECT_LT(to_boundary, 1e-5 * std::max(1.0, double(c))) << "Lp " << Lp << " c " << c << " got " << got << " want " << want;
    }
  }
  EXPECT_LT(differ, total / 10000 + 1) << differ << " of " << total << " samples changed level";
}

// The blur circle built the long way: the pixel's in-focus point F is where its chief ray meets the tilted
// plane (ray-plane intersection in 3D); lines from points on the aperture's rim to F cut the plane at depth Lp
// in a circle whose diameter, over the pixel size at that depth, is the CoC in pixels.
double cone_coc_pixels(const Camera& cam, float L, float tx_deg, float ty_deg, float phi, int px, int py, double Lp) {
  const double u = (px + 0.5 - 0.5 * cam.width) * cam.pixel_pitch, v = (0.5 * cam.height - py - 0.5) * cam.pixel_pitch;
  const double nx = -std::tan(ty_deg * kDeg), ny = -std::tan(tx_deg * kDeg), nz = 1.0;  // plane normal
  const double s = (nz * L) / (nx * u + ny * v + nz);  // chief ray (u, v, 1) s meets n.(X - (0, 0, L)) = 0
  const double F[3] = {u * s, v * s, s};
  double dmax = 0.0;
  for (int i = 0; i < 360; ++i) {
    const double th = i * 3.14159265358979 / 180.0;
    const double a[3] = {0.5 * phi * std::cos(th), 0.5 * phi * std::sin(th), 0.0};
    const double f = Lp / F[2];  // the rim-to-F line at depth Lp
    const double x = a[0] + (F[0] - a[0]) * f - u * Lp, y = a[1] + (F[1] - a[1]) * f - v * Lp;
    dmax = std::max(dmax, 2.0 * std::hypot(x, y));
  }
  return dmax / (cam.pixel_pitch * Lp);
}

TEST(FocalPlane, CocIsTheLightConeThroughTheAperture) {
  const Camera cam = axis_camera(120, 80, 30.f);
  for (auto [tx, ty] : {std::pair{25.f, -15.f}, std::pair{-60.f, 10.f}, std::pair{0.f, 45.f}}) {
    LensParams lens;
    lens.aperture_mm = 40.f;
    lens.focus_mm = 500.f;
    lens.pixel_pitch = cam.pixel_pitch;
    set_focal_plane_tilt(lens, tx, ty);
    for (auto [px, py] : {std::pair{0, 0}, std::pair{119, 79}, std::pair{60, 10}, std::pair{7, 70}}) {
      const float k = focus_depth_scale(lens, cam, px, py);
      for (double Lp : {200.0, 420.0, 499.0, 640.0, 1500.0}) {
        const double want = cone_coc_pixels(cam, 500.f, tx, ty, 40.f, px, py, Lp);
        EXPECT_NEAR(coc_pixels_tilted(lens, float(Lp), k), want, 1e-3 * want + 1e-3)
            << "tilt " << tx << "," << ty << " pixel " << px << "," << py << " Lp " << Lp;
      }
      if (k > 0.f) {
        EXPECT_LT(coc_pixels_tilted(lens, 500.f / k, k), 1e-3f) << "the pixel's own in-focus point is sharp";
      }
    }
  }
}

TEST(FocalPlane, InFocusBandIsASlabAroundThePlane) {
  const Camera cam = axis_camera(120, 80, 30.f);
  LensParams lens;
  lens.aperture_mm = 40.f;
  lens.focus_mm = 500.f;
  lens.half_range_mm = 6.f;
  lens.pixel_pitch = cam.pixel_pitch;
  set_focal_plane_tilt(lens, 30.f, -40.f);
  const double nx = -std::tan(-40.0 * kDeg), ny = -std::tan(30.0 * kDeg), nz = 1.0;
  const double nl = std::sqrt(nx * nx + ny * ny + nz * nz);
  for (auto [px, py] : {std::pair{0, 0}, std::pair{119, 79}, std::pair{60, 40}, std::pair{100, 5}}) {
    const double u = (px + 0.5 - 60.0) * cam.pixel_pitch, v = (40.0 - py - 0.5) * cam.pixel_pitch;
    const float k = focus_depth_scale(lens, cam, px, py);
    // Perpendicular distance of the point at depth Lp on this ray to the plane, independently of k.
    auto dist = [&](double Lp) { return (nx * u * Lp + ny * v * Lp + nz * (Lp - 500.0)) / nl; };
    for (double Lp = 300.0; Lp < 800.0; Lp += 0.25) {
      const double d = std::fabs(dist(Lp));
      if (d < 5.99) {
        EXPECT_EQ(coc_pixels_tilted(lens, float(Lp), k), 0.f) << "inside the slab, Lp " << Lp;
      }
      if (d > 6.01) {
        EXPECT_GT(coc_pixels_tilted(lens, float(Lp), k), 0.f) << "outside the slab, Lp " << Lp;
      }
    }
  }
}

// Camera coordinates of the fitted plane's residual at a point: Z - L - X tan(ty) - Y tan(tx).
double plane_residual(const FocalPlaneFit& f, Vec3 p) {
  return p.z - f.focus_mm - p.x * std::tan(f.tilt_y_deg * kDeg) - p.y * std::tan(f.tilt_x_deg * kDeg);
}

TEST(FocalPlane, FocusAlongFitsTheLeastTiltedPlaneThroughBothPoints) {
  const Camera cam = axis_camera(512, 512, 30.f);
  // A segment running right and away: tilt about the vertical axis only, none about the horizontal one.
  FocalPlaneFit f = fit_focal_plane(cam, {-40, 0, 450}, {40, 0, 530});
  ASSERT_TRUE(f.through_both) << f.problem;
  EXPECT_NEAR(f.tilt_x_deg, 0.f, 1e-4f);
  EXPECT_NEAR(f.tilt_y_deg, 45.f, 1e-3f);
  EXPECT_NEAR(f.focus_mm, 490.f, 1e-3f);
  // A general segment: through both points, and no plane through them is less tilted than the fit (the
  // plane through them and a third point off to the side is an example of another one).
  const Vec3 a{-30, 25, 480}, b{35, -10, 560};
  f = fit_focal_plane(cam, a, b);
  ASSERT_TRUE(f.through_both) << f.problem;
  EXPECT_NEAR(plane_residual(f, a), 0.0, 1e-3);
  EXPECT_NEAR(plane_residual(f, b), 0.0, 1e-3);
  const double fit_norm = std::hypot(std::tan(f.tilt_x_deg * kDeg), std::tan(f.tilt_y_deg * kDeg));
  for (float side : {-30.f, 30.f}) {
    const Vec3 c{10.f + side * 0.35f, 20.f + side, 500.f + side * 0.5f};
    // Slopes of the plane through a, b, c: solve the 2 x 2 system of the differences.
    const double d1x = b.x - a.x, d1y = b.y - a.y, d1z = b.z - a.z, d2x = c.x - a.x, d2y = c.y - a.y, d2z = c.z - a.z;
    const double det = d1x * d2y - d1y * d2x;
    const double sy = (d1z * d2y - d1y * d2z) / det, sx = (d1x * d2z - d1z * d2x) / det;
    EXPECT_GE(std::hypot(sx, sy), fit_norm - 1e-6);
  }
  // Depth along the segment's perpendicular across the image does not change: the plane's slope vector is
  // parallel to the segment's direction (dX, dY).
  const double sx = std::tan(f.tilt_x_deg * kDeg), sy = std::tan(f.tilt_y_deg * kDeg);
  EXPECT_NEAR(sy * (b.y - a.y) - sx * (b.x - a.x), 0.0, 1e-4);
}

TEST(FocalPlane, FocusAlongRespectsTheTiltLimits) {
  const Camera cam = axis_camera(512, 512, 30.f);
  // Least tilted would need 72 degrees about the vertical axis; a plane through both points within 70 exists
  // once it also tilts about the horizontal axis.
  FocalPlaneFit f = fit_focal_plane(cam, {0, 0, 500}, {10, 2, 532});
  ASSERT_TRUE(f.through_both) << f.problem;
  EXPECT_LE(std::fabs(f.tilt_x_deg), kMaxTiltDeg + 1e-3f);
  EXPECT_LE(std::fabs(f.tilt_y_deg), kMaxTiltDeg + 1e-3f);
  EXPECT_NEAR(plane_residual(f, {0, 0, 500}), 0.0, 1e-3);
  EXPECT_NEAR(plane_residual(f, {10, 2, 532}), 0.0, 1e-3);
  // Steeper than any plane within the limits: the largest tilt in the segment's direction, through its midpoint.
  f = fit_focal_plane(cam, {0, 0, 500}, {10, 10, 560});
  EXPECT_FALSE(f.through_both);
  EXPECT_FALSE(f.problem.empty());
  EXPECT_NEAR(f.tilt_x_deg, kMaxTiltDeg, 1e-3f);
  EXPECT_NEAR(f.tilt_y_deg, kMaxTiltDeg, 1e-3f);
  EXPECT_NEAR(plane_residual(f, {5, 5, 530}), 0.0, 1e-3);
  // On one line of sight there is no plane of focus through both (it would pass through the lens).
  f = fit_focal_plane(cam, {10, 5, 400}, {20, 10, 800});
  EXPECT_EQ(f.focus_mm, 0.f);
  EXPECT_NE(f.problem.find("line of sight"), std::string::npos) << f.problem;
  f = fit_focal_plane(cam, {10, 5, -40}, {20, 10, 800});
  EXPECT_EQ(f.focus_mm, 0.f);
  EXPECT_FALSE(f.problem.empty());
}

TEST(FocalPlane, SceneKeysAreValidatedAndReachTheLens) {
  Scene s = parse_scene_text("[lens]\naperture_mm = 20\ntilt_x_deg = 12.5\ntilt_y_deg = -30\n", "t.toml");
  Volume v = load_scene_volume(parse_scene_text("[volume]\nsource = \"phantom:cube\"\nphantom_size = 8\n", "c"));
  RenderParams p = build_render_params(s, v);
  EXPECT_NEAR(p.lens.tilt_slope_x, std::tan(12.5f * kDeg), 1e-6f);
  EXPECT_NEAR(p.lens.tilt_slope_y, std::tan(-30.f * kDeg), 1e-6f);
  try {
    parse_scene_text("[lens]\ntilt_x_deg = 75\n", "t.toml");
    FAIL() << "a tilt beyond the limit must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("lens.tilt_x_deg"), std::string::npos) << e.what();
  }
}

// ---- On the oblique-vessel phantom: sharpness along the vessel's projected centre line ----

constexpr const char* kObliqueScene = R"(
[volume]
source = "phantom:oblique-vessel"
phantom_size = 128
[tf]
preset = "ct-angiography"
[camera]
fov = 30
distance = 420
[lens]
aperture_mm = 80
half_range_mm = 6                  # the in-focus slab covers the vessel's 11 mm diameter
[effects]
dof = "full-kernel"
[quality]
width = 160
height = 120
step_mm = 1.0
)";

// Image position of a patient point.
bool project(const Camera& c, Vec3 p, float* x, float* y) {
  const Vec3 d = p - c.position;
  const float z = dot(d, c.forward);
  if (!(z > 0.f)) return false;
  *x = dot(d, c.right) / z / c.pixel_pitch + 0.5f * float(c.width) - 0.5f;
  *y = 0.5f * float(c.height) - 0.5f - dot(d, c.up) / z / c.pixel_pitch;
  return true;
}

// Gradient energy of the luminance in a (2r+1)^2 window around (x, y).
double gradient_energy(const Image& im, int x, int y, int r) {
  auto lum = [&](int i, int j) {
    const Vec4& p = im.at(i, j);
    return (p.x + p.y + p.z) / 3.0;
  };
  double e = 0.0;
  for (int j = y - r; j <= y + r; ++j)
    for (int i = x - r; i <= x + r; ++i) {
      const double gx = lum(i + 1, j) - lum(i - 1, j), gy = lum(i, j + 1) - lum(i, j - 1);
      e += gx * gx + gy * gy;
    }
  return e;
}

// Sharpness (gradient energy against the full-focus image) at points spread along the centre line.
std::vector<double> sharpness_along(const Image& img, const Image& full_focus, const Camera& cam, Vec3 a, Vec3 b) {
  std::vector<double> out;
  const int r = 3;
  for (int i = 0; i <= 40; ++i) {
    const float s = 0.1f + 0.8f * float(i) / 40.f;
    float x, y;
    if (!project(cam, a + (b - a) * s, &x, &y)) continue;
    const int ix = int(std::lround(x)), iy = int(std::lround(y));
    if (ix < r + 1 || iy < r + 1 || ix >= cam.width - r - 1 || iy >= cam.height - r - 1) continue;
    out.push_back(gradient_energy(img, ix, iy, r) / std::max(1e-12, gradient_energy(full_focus, ix, iy, r)));
  }
  return out;
}

TEST(FocalPlane, FocusAlongKeepsTheObliqueVesselSharpAlongItsLength) {
  const std::vector<Landmark> ends = phantom_landmarks("oblique-vessel");
  ASSERT_EQ(ends.size(), 2u);
  const Vec3 a = ends[0].position, b = ends[1].position;
  const Image full_focus = test::render_scene(kObliqueScene, {"lens.aperture_mm=0"}).image;
  // Untilted: the focus at the vessel's middle (the volume's centre, the default focus distance).
  const test::Rendered flat = test::render_scene(kObliqueScene);
  // Focus along: pick the vessel where it shows at 15% and 85% of its length, as the kiosk's picks do.
  Scene s = parse_scene_text(kObliqueScene, "oblique");
  Volume vol = load_scene_volume(s);
  RenderParams p = build_render_params(s, vol);
  TransferTable table = build_transfer_table(s, vol);
  CpuSampler sampler{vol.voxels.data(), vol.dims.x, vol.dims.y, vol.dims.z};
  Vec3 picked[2];
  for (int i = 0; i < 2; ++i) {
    float x, y;
    ASSERT_TRUE(project(p.camera, a + (b - a) * (i == 0 ? 0.15f : 0.85f), &x, &y));
    ASSERT_TRUE(first_hit_point(p, sampler, table.view(), x, y, &picked[i])) << "pick " << i;
  }
  const FocalPlaneFit fit = fit_focal_plane(p.camera, picked[0], picked[1]);
  ASSERT_TRUE(fit.through_both) << fit.problem;
  char buf[3][64];
  std::snprintf(buf[0], 64, "lens.focus_mm=%.4f", fit.focus_mm);
  std::snprintf(buf[1], 64, "lens.tilt_x_deg=%.4f", fit.tilt_x_deg);
  std::snprintf(buf[2], 64, "lens.tilt_y_deg=%.4f", fit.tilt_y_deg);
  const test::Rendered along = test::render_scene(kObliqueScene, {buf[0], buf[1], buf[2]});

  const std::vector<double> s_flat = sharpness_along(flat.image, full_focus, p.camera, a, b);
  const std::vector<double> s_along = sharpness_along(along.image, full_focus, p.camera, a, b);
  ASSERT_GE(s_along.size(), 30u) << "the centre line lies in the image";
  int sharp_flat = 0, sharp_along = 0;
  std::printf("[focus-along] plane L=%.1f tilt_x=%.2f tilt_y=%.2f\n[focus-along] s  untilted  along\n", fit.focus_mm,
              fit.tilt_x_deg, fit.tilt_y_deg);
  for (size_t i = 0; i < s_along.size(); ++i) {
    std::printf("[focus-along] %2zu %8.3f %7.3f\n", i, s_flat[i], s_along[i]);
    sharp_flat += s_flat[i] > 0.6;
    sharp_along += s_along[i] > 0.6;
  }
  // Sharp (at least 60% of the full-focus gradient energy) everywhere along the vessel with focus along...
  EXPECT_EQ(sharp_along, int(s_along.size()));
  // ... while the untilted lens keeps a short piece around the focus distance sharp and blurs the rest.
  EXPECT_LT(sharp_flat, int(0.4 * double(s_flat.size())));
  EXPECT_GT(sharp_flat, 0) << "the untilted lens is focused on the vessel's middle";
}

TEST(FocalPlane, TiltedGroundTruthDiffersFromTheUntiltedOne) {
  const std::vector<std::string> base = {"effects.dof=\"full-kernel\"", "lens.aperture_mm=80", "quality.width=48",
                                         "quality.height=48"};
  std::vector<std::string> tilted = base;
  tilted.push_back("lens.tilt_x_deg=35");
  tilted.push_back("lens.tilt_y_deg=-25");
  const Image flat = test::render_scene(test::kSmallAngio, base).image;
  const Image tilt = test::render_scene(test::kSmallAngio, tilted).image;
  EXPECT_TRUE(test::all_finite(tilt));
  EXPECT_GT(test::rmse(flat, tilt), 0.01) << "the tilt changes which parts are blurred";
}

}  // namespace
}  // namespace fdvr
