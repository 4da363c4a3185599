#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/raycast.h"
#include "kernels/transfer_function.h"

namespace fdvr {
namespace {

TEST(TransferFunction, OpacityPerReferenceStepBecomesExtinction) {
  TransferFunction tf;
  tf.reference_step_mm = 2.f;
  tf.materials.push_back({"m", {1, 0, 0}, {{0.f, 0.5f}, {10.f, 0.5f}}, 3});
  TransferTable t = bake(tf, 0.f, 10.f, 64);
  // a0 = 0.5 per 2 mm: sigma = ln 2 / 2 per mm; a step of 2 mm gives back exactly 0.5, 1 mm gives 1 - sqrt(0.5).
  Sample s2 = classify(t.view(), 5.f, 2.f), s1 = classify(t.view(), 5.f, 1.f);
  EXPECT_NEAR(s2.a, 0.5f, 1e-6f);
  EXPECT_NEAR(s1.a, 1.f - std::sqrt(0.5f), 1e-6f);
  EXPECT_EQ(s1.blur, 3);
}

TEST(TransferFunction, OpaqueAndStiffStayInRange) {
  TransferFunction tf;
  tf.materials.push_back({"opaque", {1, 1, 1}, {{0.f, 1.f}, {1.f, 1.f}}, 1});
  TransferTable t = bake(tf, 0.f, 1.f, 16);
  for (float ds : {1e-6f, 1e-3f, 1.f, 1e3f, 1e6f}) {
    Sample s = classify(t.view(), 0.5f, ds);
    EXPECT_GE(s.a, 0.f);
    EXPECT_LE(s.a, 1.f);
    EXPECT_FALSE(std::isnan(s.a));
  }
  EXPECT_EQ(classify(t.view(), 0.5f, 1.f).a, 1.f);
}

TEST(TransferFunction, OverlapsCombineAsIndependentAbsorbersAndDominantBlurWins) {
  TransferFunction tf;
  tf.materials.push_back({"a", {1, 0, 0}, {{0.f, 0.2f}, {10.f, 0.2f}}, 4});
  tf.materials.push_back({"b", {0, 0, 1}, {{0.f, 0.6f}, {10.f, 0.6f}}, 9});
  TransferTable t = bake(tf, 0.f, 10.f, 32);
  Sample s = classify(t.view(), 5.f, 1.f);
  EXPECT_NEAR(s.a, 1.f - 0.8f * 0.4f, 1e-5f);
  EXPECT_NEAR(s.c.x, 0.25f, 1e-5f);  // opacity-weighted colour: 0.2 red + 0.6 blue
  EXPECT_NEAR(s.c.z, 0.75f, 1e-5f);
  EXPECT_EQ(s.blur, 9);
}

TEST(TransferFunction, WindowLevelShiftMovesEveryControlPoint) {
  TransferFunction tf;
  tf.materials.push_back({"m", {1, 1, 1}, {{100.f, 0.f}, {200.f, 1.f}}, 1});
  tf.level_shift = 50.f;
  EXPECT_NEAR(material_opacity(tf, tf.materials[0], 200.f), 0.5f, 1e-6f);
  EXPECT_EQ(material_opacity(tf, tf.materials[0], 140.f), 0.f);
}

}  // namespace
}  // namespace fdvr

namespace fdvr {
namespace {

TEST(TransferFunction, NominalStepTableMatchesTheExponential) {
  // The per-step table interpolates opacity where the exponential of the interpolated extinction would: within
  // kNominalAlphaError on every value, for smooth and steep ramps, a jump to opaque, coarse and fine tables and
  // short and long steps (the pairs where interpolation would err more are marked and take the exponential).
  TransferFunction smooth;
  smooth.materials.push_back({"m", {1, 0, 0}, {{0.f, 0.f}, {5.f, 0.9f}, {10.f, 0.2f}}, 1});
  TransferFunction steep;
  steep.materials.push_back({"ramp", {0, 1, 0}, {{2.f, 0.f}, {2.05f, 0.95f}, {6.f, 0.95f}, {6.01f, 0.f}}, 1});
  steep.materials.push_back({"opaque", {0, 0, 1}, {{7.f, 0.f}, {7.001f, 1.f}, {10.f, 1.f}}, 1});
  int marked_total = 0;
  for (const TransferFunction* tf : {&smooth, &steep})
    for (int size : {2, 256, 4096})
      for (float ds : {0.05f, 0.7f, 3.f}) {
        TransferTable t = bake(*tf, 0.f, 10.f, size);
        std::vector<Vec4> rgba(t.rgb_sigma.size());
        nominal_step_rgba(t, ds, rgba.data());
        for (const Vec4& e : rgba) marked_total += e.w < 0.f;
        TransferTableView fast = t.view();
        fast.rgba_nominal = rgba.data();
        fast.nominal_ds = ds;
        for (float v = 0.f; v <= 10.f; v += 0.00731f) {
          const Sample a = classify(fast, v, ds), b = classify(t.view(), v, ds);
          ASSERT_NEAR(a.a, b.a, kNominalAlphaError + 2e-7) << "v " << v << " size " << size << " ds " << ds;
          ASSERT_EQ(a.c.x, b.c.x) << v;
          ASSERT_EQ(a.c.y, b.c.y) << v;
          ASSERT_EQ(a.c.z, b.c.z) << v;
          ASSERT_EQ(a.blur, b.blur) << v;
        }
      }
  EXPECT_GT(marked_total, 0) << "the steep ramps and the jump must mark some pairs";
}

TEST(TransferFunction, TheClearRangeIsExactlyWhereTheOpacityIsZero) {
  // classify skips the table read in the clear range (TransferTableView): there the full classification must give
  // opacity exactly 0, and everywhere else classify must give what it gives with no clear range at all. Materials
  // away from both ends, touching the top entry, touching the bottom one; coarse and fine tables; the frame's
  // per-step table and the exponential; values on entries, just beside them and beyond the table.
  std::vector<TransferFunction> tfs(4);
  tfs[0].materials.push_back({"middle", {1, 0, 0}, {{3.f, 0.f}, {4.f, 0.6f}, {6.f, 0.f}}, 5});
  tfs[1].materials.push_back({"top", {0, 1, 0}, {{8.f, 0.f}, {9.f, 0.9f}, {10.f, 0.9f}}, 2});
  tfs[2].materials.push_back({"bottom", {0, 0, 1}, {{0.f, 0.5f}, {1.f, 0.5f}, {1.5f, 0.f}}, 3});
  tfs[3].materials.push_back({"none", {1, 1, 1}, {{20.f, 0.f}, {30.f, 1.f}}, 1});  // nothing visible in [0, 10]
  int cleared = 0;
  for (const TransferFunction& tf : tfs)
    for (int size : {2, 3, 16, 4096})
      for (float ds : {0.7f, 0.3f}) {
        TransferTable t = bake(tf, 0.f, 10.f, size);
        std::vector<Vec4> rgba(t.rgb_sigma.size());
        nominal_step_rgba(t, 0.7f, rgba.data());
        TransferTableView fast = t.view();
        fast.rgba_nominal = rgba.data();
        fast.nominal_ds = 0.7f;  // ds = 0.7 reads the per-step table, 0.3 takes the exponential
        TransferTableView reference = fast;
        reference.clear_below = -1.f;
        reference.clear_above = 3.0e38f;
        std::vector<float> values;
        for (float v = -1.f; v <= 11.f; v += 0.0137f) values.push_back(v);
        for (int k = 0; k < size; ++k) {
          const float v = t.v0 + float(k) / fast.inv_dv;
          values.insert(values.end(), {v, std::nextafter(v, -1e9f), std::nextafter(v, 1e9f)});
        }
        for (float v : values) {
          const Sample a = classify(fast, v, ds), b = classify(reference, v, ds);
          const float f = clampf((v - fast.v0) * fast.inv_dv, 0.f, float(size - 1));
          const bool clear = f < fast.clear_below || f >= fast.clear_above;
          cleared += clear;
          ASSERT_EQ(a.a, b.a) << "v " << v << " size " << size << " ds " << ds;
          ASSERT_EQ(a.blur, b.blur) << v;
          if (clear) ASSERT_EQ(b.a, 0.f) << "cleared but visible: v " << v << " size " << size;
          else ASSERT_EQ(a.c.x, b.c.x) << v;
        }
      }
  EXPECT_GT(cleared, 1000) << "the sparse tables must have clear ranges";
}

}  // namespace
}  // namespace fdvr
