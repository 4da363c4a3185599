// Design section 6 / Algorithm 4.2: focus-based chroma coding, computed by hand in the thesis's [0, 255] units, and
// what it does to a rendered frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "kernels/fbcc.h"
#include "render_helpers.h"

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

// Renders the small angiography phantom over a transparent background, so each pixel is the ray's own composite:
// its alpha is the opacity the ray gathered and its colour is premultiplied by it. Always on the reference caster,
// which is the one that codes chroma (full focus without FBCC would otherwise go to the SIMD packet caster).
test::Rendered render_over_nothing(const std::vector<std::string>& overrides) {
  return test::render_scene(test::kSmallAngio, overrides, Backend::Cpu, 1, [](RenderParams& p) {
    p.background = {0.f, 0.f, 0.f, 0.f};
    p.cpu_reference_path = true;
  });
}

// In full focus every step is at blur level 1, so gradient red-blue codes every visible step as full red and blue
// 256 / (n_max - 1): a ray's red is its opacity and its blue that times the blue step, whatever the TF's colours.
TEST(Fbcc, InFocusEveryRayIsRedByItsOwnOpacity) {
  const test::Rendered r = render_over_nothing({"effects.fbcc=\"gradient-red-blue\"", "effects.fbcc_strength=2"});
  const int n_max = r.params.lens.n_max;
  const float blue = std::min(n_max > 1 ? 256.f / float(n_max - 1) : 256.f, 255.f) / 255.f;
  int opaque = 0;
  for (const Vec4& px : r.image.pixels) {
    ASSERT_NEAR(px.x, px.w, 1e-5f);
    ASSERT_NEAR(px.z, blue * px.w, 1e-5f);
    opaque += px.w > 0.5f;
  }
  EXPECT_GT(opaque, 50);  // the phantom's vessels are in the picture
}

// FBCC recolours steps and nothing else: with every DoF method and coding, each ray gathers exactly the opacity
// it gathers without it, and stops at the same step.
TEST(Fbcc, ChangesNoOpacity) {
  for (const char* dof : {"off", "stochastic", "full-kernel", "prefiltered"})
    for (const char* mode : {"gradient-red-blue", "discrete-red-blue", "discrete-yellow-cyan"}) {
      SCOPED_TRACE(std::string(dof) + " " + mode);
      const std::string d = std::string("effects.dof=\"") + dof + "\"";
      const test::Rendered plain = render_over_nothing({d});
      const test::Rendered coded = render_over_nothing({d, std::string("effects.fbcc=\"") + mode + "\""});
      ASSERT_EQ(plain.stats.steps, coded.stats.steps);
      double colour_change = 0.0;
      for (size_t i = 0; i < plain.image.pixels.size(); ++i) {
        ASSERT_EQ(plain.image.pixels[i].w, coded.image.pixels[i].w) << "pixel " << i;
        const Vec4 &a = plain.image.pixels[i], &b = coded.image.pixels[i];
        colour_change += std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z);
      }
      EXPECT_GT(colour_change, 1.0);  // it did recolour
    }
}

}  // namespace
}  // namespace fdvr
