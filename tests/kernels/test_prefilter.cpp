// The prefiltered estimator (kernels/prefilter.h): its pyramid, its read, and what it must keep of the renderer's
// guarantees (skipping exact, no kernel work without blur, a blur closer to the full kernel's than none).
#include <gtest/gtest.h>

#include <random>

#include "kernels/prefilter_build.h"
#include "kernels/raycast.h"
#include "platform/error.h"
#include "render_helpers.h"

namespace fdvr {
namespace {

// A random-valued volume and a TF that maps every value to a different colour and opacity, so each voxel's
// classified value is distinct and an average over the wrong voxels shows.
struct Classified {
  Volume v;
  TransferTable table;
  std::vector<Vec4> nominal;
  RenderParams p;
  TransferTableView tf;
};

Classified random_classified(Int3 dims) {
  Classified c;
  c.v.dims = dims;
  c.v.units = "raw";
  c.v.voxels.resize(c.v.voxel_count());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (float& x : c.v.voxels) x = u(rng);
  const int n = 64;
  c.table.v0 = 0.f;
  c.table.v1 = 1.f;
  c.table.rgb_sigma.resize(n);
  c.table.blur.assign(n, 1);
  c.table.material.assign(n, 1);
  for (int i = 0; i < n; ++i) {
    const float f = float(i) / float(n - 1);
    c.table.rgb_sigma[size_t(i)] = {f, 1.f - f, 0.5f * f, 0.02f + 0.5f * f};
  }
  c.p.dims = dims;
  c.p.step_mm = 0.5f;
  c.p.crop_lo = {-0.5f, -0.5f, -0.5f};
  c.p.crop_hi = {float(dims.x) - 0.5f, float(dims.y) - 0.5f, float(dims.z) - 0.5f};
  c.p.empty_rgba = {0.3f, 0.4f, 0.5f, 0.f};
  c.nominal.resize(size_t(n));
  nominal_step_rgba(c.table, c.p.step_mm, c.nominal.data());
  c.tf = c.table.view();
  c.tf.rgba_nominal = c.nominal.data();
  c.tf.nominal_ds = c.p.step_mm;
  return c;
}

Vec4 classified_voxel(const Classified& c, int i, int j, int k) {
  const Sample s = classify(c.tf, c.v.at(i, j, k), c.p.step_mm);
  return {s.c.x - c.p.empty_rgba.x, s.c.y - c.p.empty_rgba.y, s.c.z - c.p.empty_rgba.z, s.a};
}

TEST(PrefilterPyramid, EvenLevelsAreTheMeanOfTheVoxelBlocksTheyCover) {
  const Classified c = random_classified({32, 16, 24});
  PrefilterPyramid pyr;
  build_prefilter_pyramid(c.v, c.tf, c.p, pyr);
  ASSERT_EQ(pyr.levels.size(), 2u) << "16 -> 8 -> 4 along y, then 2 is too small";
  for (int m = 0; m < 2; ++m) {
    const int b = 2 << m;  // level m averages b^3 voxels
    const Int3 d = pyr.dims[size_t(m)];
    EXPECT_EQ(d.x, 32 / b);
    for (int k = 0; k < d.z; k += 3)
      for (int j = 0; j < d.y; j += 2)
        for (int i = 0; i < d.x; i += 3) {
          double s[4] = {0, 0, 0, 0};
          for (int z = 0; z < b; ++z)
            for (int y = 0; y < b; ++y)
              for (int x = 0; x < b; ++x) {
                const Vec4 q = classified_voxel(c, b * i + x, b * j + y, b * k + z);
                s[0] += q.x, s[1] += q.y, s[2] += q.z, s[3] += q.w;
              }
          const Vec4 t = pyr.levels[size_t(m)][(size_t(k) * size_t(d.y) + size_t(j)) * size_t(d.x) + size_t(i)];
          const double inv = 1.0 / (b * b * b);
          EXPECT_NEAR(t.x, s[0] * inv, 1e-5);
          EXPECT_NEAR(t.y, s[1] * inv, 1e-5);
          EXPECT_NEAR(t.z, s[2] * inv, 1e-5);
          EXPECT_NEAR(t.w, s[3] * inv, 1e-5);
        }
  }
}

TEST(PrefilterPyramid, OddDimsCoverEveryVoxelOnceAndKeepAConstantField) {
  Classified c = random_classified({37, 21, 19});
  std::fill(c.v.voxels.begin(), c.v.voxels.end(), 0.6f);
  PrefilterPyramid pyr;
  build_prefilter_pyramid(c.v, c.tf, c.p, pyr);
  ASSERT_GE(pyr.levels.size(), 1u);
  const Vec4 want = classified_voxel(c, 0, 0, 0);
  for (size_t m = 0; m < pyr.levels.size(); ++m)
    for (const Vec4& t : pyr.levels[m]) {
      ASSERT_NEAR(t.w, want.w, 1e-6) << "level " << m << ": a cell with no voxel, or a voxel counted twice";
      ASSERT_NEAR(t.x, want.x, 1e-6);
    }
  EXPECT_EQ(pyr.dims[0].x, 18);
  EXPECT_EQ(pyr.dims[0].z, 9);
  // Under 8 voxels on a side there is no pyramid at all.
  Classified tiny = random_classified({40, 7, 40});
  build_prefilter_pyramid(tiny.v, tiny.tf, tiny.p, pyr);
  EXPECT_TRUE(pyr.levels.empty());
}

TEST(PrefilterPyramid, CropAndTransparencyAreEmptySpace) {
  Classified c = random_classified({16, 16, 16});
  c.p.crop_hi.x = 7.5f;  // voxels 0..7 kept along x
  c.table.rgb_sigma[0].w = 0.f;  // value 0 is transparent
  c.nominal.clear();
  c.nominal.resize(c.table.rgb_sigma.size());
  nominal_step_rgba(c.table, c.p.step_mm, c.nominal.data());
  c.v.voxels[c.v.index(0, 0, 0)] = 0.f;
  c.tf = c.table.view();
  c.tf.rgba_nominal = c.nominal.data();
  c.tf.nominal_ds = c.p.step_mm;
  PrefilterPyramid pyr;
  build_prefilter_pyramid(c.v, c.tf, c.p, pyr);
  const Int3 d = pyr.dims[0];
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 4; i < d.x; ++i) {
        const Vec4 t = pyr.levels[0][(size_t(k) * size_t(d.y) + size_t(j)) * size_t(d.x) + size_t(i)];
        ASSERT_EQ(t.w, 0.f) << "cropped away";
        ASSERT_EQ(t.x, 0.f) << "empty space holds the empty colour, i.e. zero relative to it";
      }
  // The texel holding the transparent voxel averages 7 classified voxels and one zero.
  double s = 0;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x)
        if (x || y || z) s += classified_voxel(c, x, y, z).w;
  EXPECT_NEAR(pyr.levels[0][0].w, s / 8.0, 1e-6);
}

TEST(PrefilterPyramid, ItsSupportIsWhatAReadCanSee) {
  // Exact halving: a level-m texel is 2^(m+1) voxels, read within one texel of its centre, and its farthest voxel
  // centre is 2^m - 1/2 from it: (3 2^m - 1/2) / 2^m = 3 - 2^-m / 2, largest at the coarsest level.
  PrefilterPyramid pyr;
  const Classified even = random_classified({64, 32, 32});
  build_prefilter_pyramid(even.v, even.tf, even.p, pyr);
  EXPECT_NEAR(pyr.support, 3.f - 0.5f / float(1 << (pyr.levels.size() - 1)), 1e-6);
  // Rounded-down dims give wider texels; the bound of prefilter.h still holds.
  const Classified odd = random_classified({37, 21, 19});
  build_prefilter_pyramid(odd.v, odd.tf, odd.p, pyr);
  EXPECT_GT(pyr.support, 3.f);
  EXPECT_LE(pyr.support, 16.f / 3.f);
}

TEST(PrefilterSample, ReadsTexelCentresExactlyInterpolatesLevelsAndIsZeroOutside) {
  const Classified c = random_classified({32, 32, 32});
  PrefilterPyramid pyr;
  build_prefilter_pyramid(c.v, c.tf, c.p, pyr);
  const PrefilterView pf = pyr.view();
  ASSERT_EQ(pf.levels, 3);
  // Texel (i, j, k) of level m is centred on voxel index 2^(m+1) (i + 1/2) - 1/2.
  auto centre = [](int m, int i, int j, int k) {
    const float b = float(2 << m);
    return Vec3{b * (float(i) + 0.5f) - 0.5f, b * (float(j) + 0.5f) - 0.5f, b * (float(k) + 0.5f) - 0.5f};
  };
  for (int m = 0; m < 3; ++m) {
    const Int3 d = pyr.dims[size_t(m)];
    const Vec4 t = pyr.levels[size_t(m)][(size_t(2) * size_t(d.y) + 1) * size_t(d.x) + 3];
    const Vec4 r = prefilter_sample(pf, centre(m, 3, 1, 2), float(m));
    EXPECT_NEAR(r.w, t.w, 1e-6) << "level " << m;
    EXPECT_NEAR(r.y, t.y, 1e-6) << "level " << m;
  }
  // Halfway between levels 0 and 1, at a point that is a texel centre of both: the mean of the two texels.
  const Vec3 x = centre(1, 1, 1, 1);  // voxel 5.5 = level-0 texel 2.5: between texels 2 and 3, each weight 1/2
  const Vec4 a = prefilter_sample(pf, x, 0.f), b = prefilter_sample(pf, x, 1.f), h = prefilter_sample(pf, x, 0.5f);
  EXPECT_NEAR(h.w, 0.5f * (a.w + b.w), 1e-6);
  // Far outside the box: nothing, as the texture's border addressing reads.
  const Vec4 o = prefilter_sample(pf, {-40.f, 10.f, 10.f}, 1.f);
  EXPECT_EQ(o.w, 0.f);
  EXPECT_EQ(o.x, 0.f);
  // Beyond the last level the read clamps to it.
  const Vec4 top = prefilter_sample(pf, x, 2.f), beyond = prefilter_sample(pf, x, 7.f);
  EXPECT_EQ(top.w, beyond.w);
}

TEST(PrefilterFootprint, MatchesTheKernelsSpreadAndBoundsItsReach) {
  // n points s apart: variance s^2 (n^2 - 1) / 12; a box of f read trilinearly: f^2 / 4.
  for (int n : {2, 5, 17, 30})
    for (float s : {0.7f, 1.f, 2.5f}) {
      const float f = prefilter_footprint(n, s);
      const double kernel_var = double(s) * s * (double(n) * n - 1.0) / 12.0;
      if (f > 1.f) {
        EXPECT_NEAR(f * f / 4.0, kernel_var, 1e-4 * kernel_var) << n << " " << s;
      }
      // The skip reach covers at least the kernel's own half width.
      EXPECT_GE(prefilter_reach_voxels(f, 3.f), 0.5f * float(n - 1) * s) << n << " " << s;
    }
  EXPECT_EQ(prefilter_footprint(2, 0.1f), 1.f) << "at least one voxel";
}

// A ray's strides through near blur, the in-focus band and far blur, for an untilted plane of focus, one tilted
// (k = 1.3) and one tilted past the ray (k < 0: the level falls with depth all along it).
std::vector<PrefilterStride> stride_cases() {
  LensParams lens;
  lens.aperture_mm = 60.f;
  lens.focus_mm = 500.f;
  lens.half_range_mm = 10.f;
  lens.pixel_pitch = 0.0016f;
  lens.n_max = 30;
  std::vector<PrefilterStride> out;
  for (float k : {1.f, 1.3f, -0.2f}) {
    // A 0.5 mm step on a ray 11 degrees off the axis; one pixel at unit depth over 0.6 mm voxels.
    out.push_back(PrefilterStride::make(DepthBlur::make(lens, k, 1.f), 0.5f * 0.98f, -0.3f, 0.0016f / 0.6f, 0.5f / 0.6f,
                                        1 << kPrefilterMaxStrideLog2));
  }
  return out;
}

TEST(PrefilterStride, IsAPartitionOfTheGridThatAnyLandingPointFindsAgain) {
  for (const PrefilterStride& st : stride_cases()) {
    int longest = 1, singles = 0;
    const int g_end = 4000;  // depth 0 to 1960 mm: near blur, the band at 500 / k, far blur
    for (int g = st.start_of(-1); g < g_end;) {
      const int m = st.segments_from(g);
      ASSERT_TRUE(m >= 1 && m <= (1 << kPrefilterMaxStrideLog2) && (m & (m - 1)) == 0) << m;
      EXPECT_EQ(g % m, 0) << "a stride is a dyadic block of the grid";
      for (int h = g; h < g + m; ++h) ASSERT_EQ(st.start_of(h), g) << "a march landing at " << h << " (k " << st.blur.k << ")";
      if (m > 1) {
        // Brute force over the stride's own grid boundaries: every one is blurred, and its footprint there spans
        // kPrefilterStridesPerFootprint strides.
        for (int h = g; h <= g + m; ++h) {
          const float Lp = (float(h) + st.depth_shift) * st.depth_per_index;
          const int n = st.blur.level(Lp);
          EXPECT_GT(n, 1) << "a stride never crosses the in-focus band";
          EXPECT_GE(prefilter_footprint(n, st.kernel_voxels * Lp), kPrefilterStridesPerFootprint * float(m) * st.step_voxels)
              << "depth " << Lp << " stride " << m;
        }
      } else {
        ++singles;
      }
      longest = std::max(longest, m);
      g += m;
    }
    EXPECT_EQ(longest, 1 << kPrefilterMaxStrideLog2) << "k " << st.blur.k << ": wide blur takes the longest strides";
    EXPECT_GT(singles, 0) << "sharp and lightly blurred depths take one segment a read";
  }
  const PrefilterStride base = stride_cases()[0];
  const PrefilterStride off =
      PrefilterStride::make(base.blur, base.depth_per_index, base.depth_shift, base.kernel_voxels, base.step_voxels, 1);
  for (int g = 0; g < 4000; g += 7) EXPECT_EQ(off.segments_from(off.start_of(g)), 1) << "quality.prefilter_stride = 1";
  EXPECT_EQ(PrefilterStride::make(base.blur, 1.f, 0.f, 1.f, 1.f, 12).max_log2, 3) << "12 allows strides up to 8";
  EXPECT_EQ(PrefilterStride::make(base.blur, 1.f, 0.f, 1.f, 1.f, 1 << 20).max_log2, kPrefilterMaxStrideLog2);
}

// quality.prefilter_stride: a power of two from 1 to 16; anything else is refused with the key's name.
TEST(PrefilterStride, TheSceneKeyTakesPowersOfTwoUpTo16) {
  for (const char* good : {"1", "2", "4", "8", "16"}) {
    const Scene s = parse_scene_text(apply_overrides(test::kSmallAngio, {std::string("quality.prefilter_stride=") + good}), "t");
    EXPECT_EQ(s.quality.prefilter_stride, std::stoi(good));
  }
  for (const char* bad : {"0", "3", "12", "32", "-4", "2.5", "\"8\""}) {
    try {
      parse_scene_text(apply_overrides(test::kSmallAngio, {std::string("quality.prefilter_stride=") + bad}), "t");
      ADD_FAILURE() << bad << " must be refused";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("quality.prefilter_stride"), std::string::npos) << e.what();
    }
  }
}

std::vector<std::string> with(std::vector<std::string> o, const std::string& extra) {
  o.push_back(extra);
  return o;
}

TEST(Prefiltered, EmptySpaceSkippingNeverChangesTheImage) {
  for (std::vector<std::string> o : {std::vector<std::string>{"effects.dof=\"prefiltered\"", "lens.aperture_mm=60"},
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=25", "effects.tfbb=true",
                                      "tf.blur.bone=6"},
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60", "effects.shading=true"},
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60",
                                      "clip.crop_min=[0.2, 0.1, 0.3]"},
                                     // odd dims: levels rounded down, a wider support (ItsSupportIsWhatAReadCanSee)
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60", "volume.phantom_size=61"},
                                     // strides on a tilted plane of focus; and one read a step
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60", "lens.tilt_x_deg=25"},
                                     {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60",
                                      "quality.prefilter_stride=1"}}) {
    test::Rendered a = test::render_scene(test::kSmallAngio, o);
    test::Rendered b = test::render_scene(test::kSmallAngio, with(o, "quality.empty_space_skipping=false"));
    EXPECT_TRUE(test::bit_identical(a.image, b.image)) << o[1] << " " << o.back();
    EXPECT_LE(a.stats.steps, b.stats.steps) << o.back();
    EXPECT_TRUE(test::all_finite(a.image));
    EXPECT_GT(a.stats.kernel_fetches, 0u) << "blurred steps read the pyramid";
  }
}

TEST(Prefiltered, BlursTowardsTheFullKernelWithFewerFetchesThanTheThesisMethod) {
  const std::vector<std::string> o = {"lens.aperture_mm=60", "quality.empty_space_skipping=false"};
  const test::Rendered truth = test::render_scene(test::kSmallAngio, with(o, "effects.dof=\"full-kernel\""));
  const test::Rendered sharp = test::render_scene(test::kSmallAngio, with(o, "effects.dof=\"off\""));
  const test::Rendered pre = test::render_scene(test::kSmallAngio, with(o, "effects.dof=\"prefiltered\""));
  const test::Rendered pre1 =
      test::render_scene(test::kSmallAngio, with(with(o, "effects.dof=\"prefiltered\""), "quality.prefilter_stride=1"));
  const test::Rendered sto = test::render_scene(test::kSmallAngio, with(o, "effects.dof=\"stochastic\""));
  const double e_sharp = test::rmse(sharp.image, truth.image), e_pre = test::rmse(pre.image, truth.image);
  const double e_pre1 = test::rmse(pre1.image, truth.image);
  std::printf("[prefiltered] RMSE against the full kernel: full focus %.4f, prefiltered %.4f (a read a step %.4f), "
              "stochastic %.4f; steps: prefiltered %.3fx a read a step\n",
              e_sharp, e_pre, e_pre1, test::rmse(sto.image, truth.image),
              double(pre.stats.steps) / double(pre1.stats.steps));
  EXPECT_LT(e_pre, 0.5 * e_sharp) << "it must estimate the blur, not leave the image sharp";
  EXPECT_LT(e_pre1, 0.5 * e_sharp);
  // One pyramid read per blurred step against the thesis's reflected pair of kernel points (the step counts differ
  // only where early termination comes a step sooner or later).
  EXPECT_LE(double(pre1.stats.kernel_fetches), 0.5 * double(sto.stats.kernel_fetches) * 1.01);
  EXPECT_NEAR(double(pre1.stats.steps), double(sto.stats.steps), 0.01 * double(sto.stats.steps));
  // Strides through the blurred stretches: fewer steps, and the image of one read a step, up to the change of the
  // box-filtered field over half a footprint.
  EXPECT_LT(double(pre.stats.steps), 0.8 * double(pre1.stats.steps));
  EXPECT_LT(e_pre, 1.1 * e_pre1) << "a stride costs almost no accuracy";
  EXPECT_LT(test::rmse(pre.image, pre1.image), 0.25 * e_pre1);
  // Deterministic: a second frame changes nothing.
  const test::Rendered two = test::render_scene(test::kSmallAngio, with(o, "effects.dof=\"prefiltered\""),
                                                Backend::Cpu, 2);
  EXPECT_LT(test::rmse(two.image, pre.image), 1e-6);
}

TEST(Prefiltered, ANewCropOrTransferFunctionRebuildsThePyramid) {
  Scene s = parse_scene_text(apply_overrides(test::kSmallAngio, {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60"}),
                             "test-scene");
  Volume v = load_scene_volume(s);
  RenderParams p = build_render_params(s, v);
  auto r = make_renderer(Backend::Cpu);
  r->set_volume(v);
  r->set_transfer(build_transfer_table(s, v));
  r->render(p, false);
  // Same renderer, cropped: must equal a fresh renderer's cropped image.
  Scene cropped = parse_scene_text(apply_overrides(test::kSmallAngio, {"effects.dof=\"prefiltered\"",
                                                                       "lens.aperture_mm=60", "clip.crop_max=[0.6, 1, 1]"}),
                                   "test-scene");
  RenderParams pc = build_render_params(cropped, v);
  Image reused, fresh;
  r->render(pc, false);
  r->read_image(reused);
  fresh = test::render_scene(test::kSmallAngio, {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60",
                                                 "clip.crop_max=[0.6, 1, 1]"}).image;
  EXPECT_TRUE(test::bit_identical(reused, fresh));
  // And a new TF.
  Scene bone = parse_scene_text(apply_overrides(test::kSmallAngio, {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60",
                                                                    "tf.preset=\"bone\""}),
                                "test-scene");
  r->set_transfer(build_transfer_table(bone, v));
  r->render(build_render_params(bone, v), false);
  r->read_image(reused);
  fresh = test::render_scene(test::kSmallAngio, {"effects.dof=\"prefiltered\"", "lens.aperture_mm=60",
                                                 "tf.preset=\"bone\""}).image;
  EXPECT_TRUE(test::bit_identical(reused, fresh));
}

}  // namespace
}  // namespace fdvr
