// Design section 6 / Algorithm 4.2: focus-based chroma coding, computed by hand in the thesis's [0, 255] units.
#include <gtest/gtest.h>

#include "kernels/fbcc.h"

namespace fdvr {
namespace {

constexpr int kNMax = 30;
const Vec3 kColour{200.f / 255.f, 100.f / 255.f, 50.f / 255.f};

void expect_rgb(Vec3 got, float r, float g, float b) {
  EXPECT_NEAR(got.x * 255.f, r, 1e-3f);
  EXPECT_NEAR(got.y * 255.f, g, 1e-3f);
  EXPECT_NEAR(got.z * 255.f, b, 1e-3f);
}

TEST(Fbcc, NoneKeepsNaturalColours) {
  expect_rgb(apply_fbcc(FbccMode::None, kColour, 1, kNMax, 2.f), 200, 100, 50);
  expect_rgb(apply_fbcc(FbccMode::None, kColour, 17, kNMax, 2.f), 200, 100, 50);
}

TEST(Fbcc, GradientRedBlue) {
  const float k = 256.f / 29.f;
  // In focus, b = 1: r = 29 k = 256 -> clamped to 255; g = 100 / cs; blue = k.
  expect_rgb(apply_fbcc(FbccMode::GradientRedBlue, kColour, 1, kNMax, 2.f), 255, 50, k);
  // Half blurred, b = 15: r = 15 k, blue = 15 k.
  expect_rgb(apply_fbcc(FbccMode::GradientRedBlue, kColour, 15, kNMax, 2.f), 15 * k, 50, 15 * k);
  // Fully blurred, b = n_max: no red, blue = 30 k = 264.8 -> 255.
  expect_rgb(apply_fbcc(FbccMode::GradientRedBlue, kColour, 30, kNMax, 4.f), 0, 25, 255);
}

TEST(Fbcc, DiscreteRedBlue) {
  // In focus: r = (r + 256) / 2, g and b divided by 2 cs.
  expect_rgb(apply_fbcc(FbccMode::DiscreteRedBlue, kColour, 1, kNMax, 2.f), 228, 25, 12.5f);
  // Blurred: r and g divided by 2 cs, b = (b + 256) / 2.
  expect_rgb(apply_fbcc(FbccMode::DiscreteRedBlue, kColour, 2, kNMax, 2.f), 50, 25, 153);
  expect_rgb(apply_fbcc(FbccMode::DiscreteRedBlue, kColour, 30, kNMax, 1.f), 100, 50, 153);
}

TEST(Fbcc, DiscreteYellowCyan) {
  expect_rgb(apply_fbcc(FbccMode::DiscreteYellowCyan, kColour, 1, kNMax, 3.f), 200, 100, 0);  // in focus: no blue
  expect_rgb(apply_fbcc(FbccMode::DiscreteYellowCyan, kColour, 4, kNMax, 3.f), 0, 100, 50);   // blurred: no red
}

TEST(Fbcc, OutputStaysInRangeForEveryModeAndLevel) {
  for (int m = 0; m < 4; ++m)
    for (int b = 1; b <= kNMax; ++b)
      for (float cs : {0.001f, 0.5f, 1.f, 5.f}) {
        Vec3 c = apply_fbcc(FbccMode(m), {1.f, 1.f, 1.f}, b, kNMax, cs);
        for (int i = 0; i < 3; ++i) {
          ASSERT_GE(c[i], 0.f);
          ASSERT_LE(c[i], 1.f);
        }
      }
}

}  // namespace
}  // namespace fdvr
