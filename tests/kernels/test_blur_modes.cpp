// Design sections 3-5: what each blur mode must and must not change.
#include <gtest/gtest.h>

#include "render_helpers.h"

namespace fdvr {
namespace {

using test::bit_identical;
using test::render_scene;
using test::render_volume;

TEST(DofOff, ZeroApertureIsBitIdenticalToDofOffAndDoesNoKernelWork) {
  for (const char* method :
       {"stochastic", "random", "stochastic-no-reflection", "full-kernel", "stochastic-coherent", "prefiltered"}) {
    test::Rendered off = render_scene(test::kSmallAngio, {"effects.dof=\"off\""});
    test::Rendered phi0 = render_scene(test::kSmallAngio, {std::string("effects.dof=\"") + method + "\"", "lens.aperture_mm=0"});
    EXPECT_TRUE(bit_identical(off.image, phi0.image)) << method;
    EXPECT_EQ(off.stats.kernel_fetches, 0u);
    EXPECT_EQ(phi0.stats.kernel_fetches, 0u) << method;
    EXPECT_EQ(select_variant(phi0.params).name(), "full-focus");
  }
  test::Rendered dof = render_scene(test::kSmallAngio, {"effects.dof=\"stochastic\""});
  EXPECT_GT(dof.stats.kernel_fetches, 0u) << "a real aperture does kernel work";
}

// With the camera 250 mm in front of the origin (fov 30, 72 x 48 pixels), the near block (depth 200-220 mm,
// about 1.5 mm per pixel) covers columns 0-29 and the far block (depth 280-300 mm, about 2.1 mm per pixel) columns
// 41-63; these windows keep a margin of several pixels inside each footprint.
bool in_near_only(int x, int y, int, int h) { return x >= 4 && x <= 22 && y >= h / 4 && y <= 3 * h / 4; }
bool in_far_only(int x, int y, int, int h) { return x >= 46 && x <= 59 && y >= h / 4 && y <= 3 * h / 4; }

TEST(Tfbb, SharpMaterialIsIdenticalToFullFocusWhereOnlyItIsSeen) {
  Volume v = test::two_blocks();
  // The per-pixel caster's full focus: the TFBB variant is that caster too (the CPU packet caster's full focus
  // agrees only to its 16-bit quantization, tests/kernels/test_cpu_packet.cpp).
  test::Rendered full = render_volume(v, test::kTwoBlocksScene, {"quality.cpu_caster=\"reference\""});
  for (const char* method : {"stochastic", "full-kernel"}) {
    // TFBB alone with the given method: DoF+TFBB with zero aperture.
    test::Rendered tfbb = render_volume(v, test::kTwoBlocksScene,
                                        {"effects.tfbb=true", "tf.blur.far=9", std::string("effects.dof=\"") + method + "\"",
                                         "lens.aperture_mm=0"});
    int same = 0, differ = 0;
    for (int y = 0; y < full.image.height; ++y)
      for (int x = 0; x < full.image.width; ++x) {
        const Vec4 &a = full.image.at(x, y), &b = tfbb.image.at(x, y);
        bool eq = a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w;
        if (in_near_only(x, y, full.image.width, full.image.height)) {
          ASSERT_TRUE(eq) << "near (blur 1) pixel " << x << "," << y;
          ++same;
        }
        if (in_far_only(x, y, full.image.width, full.image.height) && !eq) ++differ;
      }
    EXPECT_GT(same, 80);
    EXPECT_GT(differ, 0) << "the far material (blur 9) must look different";
  }
}

TEST(DofTfbb, AllSharpMaterialsGiveExactlyTheDofImage) {
  Volume v = test::two_blocks();
  // A blurred material whose values never occur keeps the DoF+TFBB variant running while every sample seen is
  // TFBB-sharp.
  const std::string scene = std::string(test::kTwoBlocksScene) +
                            "\n[[tf.material]]\nname = \"unused\"\nopacity = [[7.0, 0.5], [8.0, 0.5]]\nblur = 7\n";
  for (const char* method : {"stochastic", "random", "full-kernel"}) {
    std::string m = std::string("effects.dof=\"") + method + "\"";
    test::Rendered dof = render_volume(v, scene, {m});
    test::Rendered both = render_volume(v, scene, {m, "effects.tfbb=true"});
    ASSERT_EQ(select_variant(both.params).name(), std::string(method) + "+dof+tfbb");
    EXPECT_TRUE(bit_identical(dof.image, both.image)) << method << ": a TFBB-sharp sample takes the DoF blur of its depth";
  }
}

TEST(DofTfbb, TfbbBlurredSampleKeepsItsLevelWhateverTheLens) {
  Volume v = test::two_blocks();
  // Focus on the far block: DoF alone renders it sharp; with TFBB blur 8 it must stay at level 8, i.e. look
  // exactly like TFBB alone there. Full kernel: no randomness, so the comparison is exact. TFBB alone is
  // DoF+TFBB with zero aperture (the dispatcher then runs the TFBB-only variant).
  const std::vector<std::string> common = {"effects.dof=\"full-kernel\"", "tf.blur.far=8", "lens.focus_mm=290"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), common.begin(), common.end());
    return render_volume(v, test::kTwoBlocksScene, extra);
  };
  test::Rendered both = with({"effects.tfbb=true"});
  test::Rendered tfbb_only = with({"effects.tfbb=true", "lens.aperture_mm=0"});
  test::Rendered dof_only = with({});
  ASSERT_EQ(select_variant(tfbb_only.params).name(), "full-kernel+tfbb");
  ASSERT_EQ(select_variant(both.params).name(), "full-kernel+dof+tfbb");
  int checked = 0, dof_differs = 0;
  for (int y = 0; y < both.image.height; ++y)
    for (int x = 0; x < both.image.width; ++x) {
      if (!in_far_only(x, y, both.image.width, both.image.height)) continue;
      const Vec4 &a = both.image.at(x, y), &b = tfbb_only.image.at(x, y), &c = dof_only.image.at(x, y);
      ASSERT_EQ(a.x, b.x) << x << "," << y;
      ASSERT_EQ(a.y, b.y) << x << "," << y;
      ASSERT_EQ(a.z, b.z) << x << "," << y;
      if (a.x != c.x) ++dof_differs;
      ++checked;
    }
  EXPECT_GT(checked, 80);
  EXPECT_GT(dof_differs, checked / 2) << "DoF's focus must not override TFBB's blur";
  // And the near block (TFBB-sharp, out of focus) takes its DoF blur: identical to DoF alone there.
  for (int y = 0; y < both.image.height; ++y)
    for (int x = 0; x < both.image.width; ++x)
      if (in_near_only(x, y, both.image.width, both.image.height)) {
        ASSERT_EQ(both.image.at(x, y).y, dof_only.image.at(x, y).y);
      }
}

TEST(EdgeHighlighting, EmptySpaceColourOnlyShowsAtBlurredEdgesAndNeverAsFog) {
  Volume v = test::two_blocks();
  std::vector<std::string> dof = {"effects.dof=\"full-kernel\"", "lens.focus_mm=210"};
  test::Rendered neutral = render_volume(v, test::kTwoBlocksScene, {dof[0], dof[1], "effects.edge=\"neutral\""});
  test::Rendered dark = render_volume(v, test::kTwoBlocksScene, {dof[0], dof[1], "effects.edge=\"dark\""});
  test::Rendered light = render_volume(v, test::kTwoBlocksScene, {dof[0], dof[1], "effects.edge=\"light\""});
  EXPECT_GT(test::rmse(dark.image, light.image), 1e-3) << "blurred edges take the empty-space colour";
  int bg = 0;
  for (int y = 0; y < neutral.image.height; ++y)
    for (int x = 0; x < neutral.image.width; ++x) {
      // Rows far above and below the blocks see nothing: background there, whatever the edge colour.
      if (y > 1 && y < neutral.image.height - 2) continue;
      for (const test::Rendered* r : {&neutral, &dark, &light}) ASSERT_EQ(r->image.at(x, y).x, 0.f) << "fog at " << x << "," << y;
      ++bg;
    }
  EXPECT_GT(bg, 0);
  // Without blur the edge colour has no effect at all.
  test::Rendered a = render_volume(v, test::kTwoBlocksScene, {"effects.edge=\"dark\""});
  test::Rendered b = render_volume(v, test::kTwoBlocksScene, {"effects.edge=\"light\""});
  EXPECT_TRUE(bit_identical(a.image, b.image));
}

}  // namespace
}  // namespace fdvr
