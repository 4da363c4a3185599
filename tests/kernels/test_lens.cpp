// Design section 2: thin-lens circle of confusion, blur levels and every extreme case.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "kernels/lens.h"
#include "platform/error.h"
#include "render_helpers.h"

namespace fdvr {
namespace {

LensParams thesis_example() {
  LensParams l;
  l.aperture_mm = 40.f;
  l.focus_mm = 500.f;
  l.pixel_pitch = 2.f * std::tan(30.f * 3.14159265f / 180.f) / 512.f;  // fov 60 degrees, W = 512
  return l;
}

TEST(Lens, DesignPageWorkedExample) {
  LensParams l = thesis_example();
  // c_px = Phi |L' - L| / (L' L) * W / (2 tan(fov/2)) = 40 * 100 / 300000 * 443.4 = 5.91
  EXPECT_NEAR(coc_pixels(l, 600.f), 40.0 * 100.0 / (600.0 * 500.0) * 512.0 / (2.0 * std::tan(M_PI / 6)), 1e-3);
  EXPECT_NEAR(coc_pixels(l, 600.f), 5.91, 0.01);
  EXPECT_EQ(dof_blur_level(l, 600.f), 7);
}

TEST(Lens, InFocusBandSubtractsTheHalfRange) {
  LensParams l = thesis_example();
  l.half_range_mm = 30.f;
  EXPECT_EQ(coc_pixels(l, 520.f), 0.f);  // inside the band
  EXPECT_EQ(dof_blur_level(l, 470.f), 1);
  // Outside: |L' - L| - h = 70 instead of 100.
  EXPECT_NEAR(coc_pixels(l, 600.f), 40.0 * 70.0 / (600.0 * 500.0) / l.pixel_pitch, 1e-3);
}

TEST(Lens, ZeroApertureIsInFocusEverywhere) {
  LensParams l = thesis_example();
  l.aperture_mm = 0.f;
  for (float d : {-5.f, 0.f, 1e-3f, 300.f, 500.f, 1e9f}) {
    EXPECT_EQ(coc_pixels(l, d), 0.f);
    EXPECT_EQ(dof_blur_level(l, d), 1);
  }
}

TEST(Lens, SampleAtOrBehindTheLensIsMaximallyBlurred) {
  LensParams l = thesis_example();
  EXPECT_EQ(dof_blur_level(l, 0.f), l.n_max);
  EXPECT_EQ(dof_blur_level(l, -10.f), l.n_max);
  EXPECT_EQ(dof_blur_level(l, 1e-6f), l.n_max);  // the limit as L' -> 0+
}

TEST(Lens, BlurLevelIsClampedToNMax) {
  LensParams l = thesis_example();
  l.aperture_mm = 1000.f;
  EXPECT_EQ(dof_blur_level(l, 5000.f), 30);
  l.n_max = 12;
  EXPECT_EQ(dof_blur_level(l, 5000.f), 12);
  EXPECT_EQ(blur_level_from_coc(INFINITY, 1.f, 30), 30);
  EXPECT_EQ(blur_level_from_coc(NAN, 1.f, 30), 30);
  EXPECT_EQ(blur_level_from_coc(0.4f, 1.f, 30), 1);
  EXPECT_EQ(blur_level_from_coc(0.6f, 1.f, 30), 2);
}

TEST(Lens, HugeAndTinyFocusDistancesStayFinite) {
  LensParams l = thesis_example();
  l.focus_mm = 1e38f;  // everything nearer is blurred by Phi / L' in angle
  EXPECT_TRUE(std::isfinite(coc_pixels(l, 600.f)));
  EXPECT_NEAR(coc_pixels(l, 600.f), 40.0 / 600.0 / l.pixel_pitch, 1e-2);
  l.focus_mm = 1e-30f;  // focus at the lens: all real samples far out of focus
  EXPECT_EQ(dof_blur_level(l, 600.f), l.n_max);
  EXPECT_FALSE(std::isnan(coc_pixels(l, 600.f)));
}

// DepthBlur::level is written with selects for the GPU's sake. Here is the same rule branch by branch, as the
// design states it; the two must give the same level for every input, the lens's and the depth's extremes included.
int level_branch_by_branch(const DepthBlur& b, float Lp) {
  if (!b.on) return 1;
  if (!(Lp > 0.f)) return b.n_max;
  const float excess = std::fabs(b.k * Lp - b.focus) - b.band;
  if (!(excess > 0.f)) return 1;
  return blur_level_from_coc(b.scale * excess / Lp, 1.f, b.n_max);
}

TEST(Lens, DepthBlurLevelWithSelectsIsTheBranchByBranchRule) {
  const float inf = INFINITY, nan = NAN, tiny = std::numeric_limits<float>::denorm_min();
  const std::vector<float> depths = {0.f, -0.f, -10.f, tiny, 1e-30f, 1e-6f, 0.5f, 1.f, 49.9f, 400.f, 499.99f, 500.f,
                                     500.01f, 1234.f, 1e6f, 1e30f, 3e38f, inf, -inf, nan};
  const std::vector<float> scales = {0.f, -1.f, 1e-30f, 0.02f, 3.f, 600.f, 1e30f, inf, nan};
  const std::vector<float> ks = {1.f, 0.7f, 1.8f, 0.f, -0.5f};
  uint32_t state = 99u;
  auto uniform = [&](float lo, float hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * float(state >> 8) * (1.f / 16777216.f);
  };
  long checked = 0;
  for (float scale : scales)
    for (float k : ks)
      for (float band : {0.f, 20.f, 800.f})
        for (int n_max : {2, 7, 30, 64}) {
          DepthBlur b;
          b.on = true;
          b.k = k;
          b.focus = 500.f;
          b.band = band;
          b.scale = scale;
          b.n_max = n_max;
          for (float Lp : depths) {
            ASSERT_EQ(b.level(Lp), level_branch_by_branch(b, Lp)) << "Lp " << Lp << " scale " << scale << " k " << k;
            ++checked;
          }
          // Densely through the levels: every boundary between two levels is crossed many times.
          for (int i = 0; i < 3000; ++i) {
            const float Lp = uniform(1.f, 3000.f);
            ASSERT_EQ(b.level(Lp), level_branch_by_branch(b, Lp)) << "Lp " << Lp << " scale " << scale << " k " << k;
            ++checked;
          }
        }
  DepthBlur off;  // no aperture: sharp everywhere, whatever the depth
  for (float Lp : depths) EXPECT_EQ(off.level(Lp), 1) << Lp;
  EXPECT_GT(checked, 500000);
}

TEST(Lens, DofAndTfbbRuleOfAlgorithm41) {
  EXPECT_EQ(combined_blur_level(1, 9), 9);  // sharp by TFBB: takes the DoF blur of its depth
  EXPECT_EQ(combined_blur_level(5, 1), 5);  // blurred by TFBB: stays at its TFBB level
  EXPECT_EQ(combined_blur_level(5, 20), 5);
  EXPECT_EQ(combined_blur_level(1, 1), 1);
}

TEST(Lens, FocusInsideTheFocalLengthIsRejectedWithAClearMessage) {
  try {
    test::render_scene(test::kSmallAngio, {"lens.focal_length_mm=700", "lens.focus_mm=650"});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("lens.focus_mm"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("focal length"));
  }
  // Magnification m gives f = m L / (1 + m) < L: always a real image.
  LensSpec ls;
  ls.magnification = 2.f;
  EXPECT_NEAR(focal_length_mm(ls, 600.f), 400.f, 1e-3);
}

}  // namespace
}  // namespace fdvr
