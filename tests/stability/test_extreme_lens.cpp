// Extreme lens settings (design section 2): Phi = 0, L' <= 0, L <= f, n beyond n_max, huge and tiny focus
// distances, and the largest aperture with the focus on the near and the far face.
#include <gtest/gtest.h>

#include <cmath>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "kernels/lens.h"
#include "platform/error.h"
#include "stability_util.h"

namespace fdvr::stability {
namespace {

const char* kSphereScene = R"(
[volume]
source = "phantom:sphere"
phantom_size = 16
[tf]
units = "raw"
[[tf.material]]
name = "ball"
color = [0.9, 0.5, 0.2]
opacity = [[0.2, 0.0], [0.8, 0.5], [1.0, 0.5]]
[camera]
yaw = 20
pitch = 10
[quality]
width = 32
height = 32
step_mm = 2.0
)";

Scene sphere_scene(const std::vector<std::string>& overrides) {
  return parse_scene_text(apply_overrides(kSphereScene, overrides), "<stability>");
}

Image render_scene(const Scene& s) {
  Volume v = load_scene_volume(s);
  RenderParams p = build_render_params(s, v);
  return render_cpu(v, build_transfer_table(s, v), p).image;
}

TEST(ExtremeLens, ZeroApertureIsExactlyFullFocus) {
  // Expected: Phi = 0 with DoF on selects the plain variant and renders bit for bit the full-focus image.
  Scene off = sphere_scene({});
  Scene zero = sphere_scene({"effects.dof=\"stochastic\"", "lens.aperture_mm=0"});
  Volume v = load_scene_volume(zero);
  EXPECT_EQ(select_variant(build_render_params(zero, v)).name(), "full-focus");
  EXPECT_EQ(build_render_params(zero, v).blur_margin_index, 0.f);
  Image a = render_scene(off), b = render_scene(zero);
  ASSERT_EQ(count_bad_pixels(a), 0u);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    ASSERT_EQ(a.pixels[i].x, b.pixels[i].x) << i;
    ASSERT_EQ(a.pixels[i].w, b.pixels[i].w) << i;
  }
  LensParams lens;
  lens.aperture_mm = 0.f;
  lens.pixel_pitch = 1e-3f;
  EXPECT_EQ(coc_pixels(lens, 100.f), 0.f);
  EXPECT_EQ(dof_blur_level(lens, 1e-30f), 1);
}

TEST(ExtremeLens, InFocusBandCoveringTheVolumeIsFullFocus) {
  // An in-focus band wider than the volume (every sample n = 1): the DoF variant runs but blurs nothing.
  // Expected: the full-focus image (to float rounding), on the sphere and on a volume with empty space and
  // structure touching its faces.
  for (int size : {16, 48}) {
    Scene off = sphere_scene({"volume.phantom_size=" + std::to_string(size)});
    Scene band = sphere_scene({"volume.phantom_size=" + std::to_string(size), "effects.dof=\"stochastic\"",
                               "lens.aperture_mm=40", "lens.half_range_mm=1e7"});
    Image a = render_scene(off), b = render_scene(band);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    double max_diff = 0.0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
      max_diff = std::max({max_diff, double(std::fabs(a.pixels[i].x - b.pixels[i].x)),
                           double(std::fabs(a.pixels[i].w - b.pixels[i].w))});
    EXPECT_LT(max_diff, 1e-5) << "phantom size " << size;
  }
}

// DoF rays march through the blur margin outside the volume (design section 4). A sample in focus (n = 1) must
// still count only the part of its segment inside the volume. Expected: every in-focus DoF ray of a homogeneous
// box composites to 1 - exp(-sigma * chord), exactly like the full-focus ray.
// (Found by this test: DoF rays used to clip the centre's segment to the widened margin interval, so the
// segment straddling a face was sampled at its unclipped midpoint with the full step: alpha off by up to 0.27.)
TEST(ExtremeLens, InFocusDofRaysClipTheirSegmentsAtTheVolumeFaces) {
  Volume v = box_volume({16, 16, 16}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.5);
  RenderParams p = camera_params(v, {3, 2, -40}, {-3, -2, 40}, 30.f, 24, 24, 0.7f);
  p.dof = true;
  p.sampling = KernelSampling::Stochastic;
  p.lens.aperture_mm = 40.f;
  p.lens.focus_mm = 40.f;
  p.lens.half_range_mm = 1e7f;  // every sample in focus
  p.blur_margin_index = 3.f;    // as for a scene whose blur reaches 3 voxels elsewhere
  Rendered sharp = render_cpu(v, t, camera_params(v, {3, 2, -40}, {-3, -2, 40}, 30.f, 24, 24, 0.7f));
  Rendered dof = render_cpu(v, t, p);
  ASSERT_EQ(count_bad_pixels(dof.image), 0u);
  double max_diff = 0.0;
  for (size_t i = 0; i < dof.image.pixels.size(); ++i)
    max_diff = std::max(max_diff, double(std::fabs(dof.image.pixels[i].w - sharp.image.pixels[i].w)));
  EXPECT_LT(max_diff, 1e-5);
}

TEST(ExtremeLens, SampleAtOrBehindTheLensIsMaximallyBlurred) {
  // Expected: L' <= 0 gives an infinite circle of confusion and so n = n_max, never NaN.
  LensParams lens;
  lens.aperture_mm = 20.f;
  lens.focus_mm = 500.f;
  lens.pixel_pitch = 1e-3f;
  lens.n_max = 30;
  for (float lp : {0.f, -0.f, -1.f, -1e30f, -INFINITY}) {
    EXPECT_TRUE(std::isinf(coc_pixels(lens, lp))) << lp;
    EXPECT_EQ(dof_blur_level(lens, lp), 30) << lp;
  }
  EXPECT_EQ(dof_blur_level(lens, NAN), 30);
  // Just in front of the lens: finite and huge, clamped.
  EXPECT_EQ(dof_blur_level(lens, 1e-30f), 30);
}

TEST(ExtremeLens, CameraInsideVolumeWithDepthOfField) {
  // The camera inside the sphere: samples start at L' ~ 0 (n = n_max). Expected: finite, in [0, 1].
  Scene s = sphere_scene({"effects.dof=\"stochastic\"", "lens.aperture_mm=40", "camera.distance=10",
                          "lens.focus_mm=50"});
  Image img = render_scene(s);
  EXPECT_EQ(count_bad_pixels(img), 0u);
}

TEST(ExtremeLens, FocusAtOrInsideFocalLengthIsRejected) {
  // L <= f: no real image; build_render_params throws InputError naming the key.
  Scene s = sphere_scene({"lens.aperture_mm=10", "lens.focal_length_mm=600", "lens.focus_mm=500"});
  Volume v = load_scene_volume(s);
  try {
    build_render_params(s, v);
    FAIL() << "L < f accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lens.focus_mm"), std::string::npos) << e.what();
  }
  Scene eq = sphere_scene({"lens.aperture_mm=10", "lens.focal_length_mm=500", "lens.focus_mm=500"});
  EXPECT_THROW(build_render_params(eq, v), InputError);
}

TEST(ExtremeLens, KernelSizeBeyondNmaxIsClamped) {
  // Expected: n = clamp(1 + round(blur_scale * c), 1, n_max) for any c, including inf and NaN.
  for (int n_max : {1, 2, 30}) {
    EXPECT_EQ(blur_level_from_coc(1e30f, 1.f, n_max), n_max);
    EXPECT_EQ(blur_level_from_coc(INFINITY, 1.f, n_max), n_max);
    EXPECT_EQ(blur_level_from_coc(NAN, 1.f, n_max), n_max);
    EXPECT_EQ(blur_level_from_coc(5.f, 100.f, n_max), n_max);
    EXPECT_EQ(blur_level_from_coc(0.f, 1.f, n_max), 1);
    EXPECT_EQ(blur_level_from_coc(-3.f, 1.f, n_max), 1);
  }
  EXPECT_EQ(blur_level_from_coc(2.4f, 1.f, 30), 3);
  EXPECT_EQ(blur_level_from_coc(2.6f, 1.f, 30), 4);
}

TEST(ExtremeLens, HugeAndTinyFocusDistances) {
  // Expected: the circle of confusion stays finite and non-negative (computed as (excess / L) / L'), the blur
  // level is in [1, n_max], and the rendered image is finite and bounded.
  LensParams lens;
  lens.aperture_mm = 40.f;
  lens.pixel_pitch = 1e-3f;
  for (float L : {1e-3f, 1e-1f, 1e6f, 1e9f, 3e38f}) {
    lens.focus_mm = L;
    for (float lp : {1e-3f, 1.f, 500.f, 1e9f}) {
      float c = coc_pixels(lens, lp);
      EXPECT_TRUE(c >= 0.f && !std::isnan(c)) << L << " " << lp << " " << c;
      int n = dof_blur_level(lens, lp);
      EXPECT_GE(n, 1);
      EXPECT_LE(n, lens.n_max);
    }
  }
  for (const char* focus : {"lens.focus_mm=1e9", "lens.focus_mm=0.001"}) {
    Scene s = sphere_scene({"effects.dof=\"stochastic\"", "lens.aperture_mm=40", focus});
    Image img = render_scene(s);
    EXPECT_EQ(count_bad_pixels(img), 0u) << focus;
  }
}

TEST(ExtremeLens, MaximumApertureOnLaterallyHomogeneousSlabEqualsFullFocus) {
  // A slab much wider than the view (so every kernel point lands inside it) and homogeneous across: blurring
  // it laterally changes nothing. Expected: with the largest aperture (1000 mm, the scene format's maximum) and
  // the focus on the near face or the far face, every sampling method gives the full-focus image.
  Volume v = box_volume({8, 8, 10}, {400, 400, 1}, 1.f);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) v.voxels[v.index(i, j, k)] = (k % 3 == 0) ? 1.f : 0.6f;
  TransferTable t = constant_sigma_table(0.2, {0.3f, 0.6f, 0.9f});
  RenderParams p = camera_params(v, {0, 0, -100}, {0, 0, 1}, 10.f, 24, 24, 0.25f);
  Rendered sharp = render_cpu(v, t, p);
  ASSERT_EQ(count_bad_pixels(sharp.image), 0u);
  for (float focus : {95.f, 105.f}) {  // the slab's faces are at z = -5 and +5, 100 mm from the camera
    for (KernelSampling k : {KernelSampling::Stochastic, KernelSampling::Random, KernelSampling::StochasticNoReflection,
                             KernelSampling::FullKernel}) {
      RenderParams q = p;
      q.dof = true;
      q.sampling = k;
      q.lens.aperture_mm = 1000.f;
      q.lens.focus_mm = focus;
      q.lens.n_max = 30;
      Rendered r = render_cpu(v, t, q);
      ASSERT_EQ(count_bad_pixels(r.image), 0u);
      double max_diff = 0.0;
      for (size_t i = 0; i < r.image.pixels.size(); ++i)
        max_diff = std::max(max_diff, double(std::fabs(r.image.pixels[i].w - sharp.image.pixels[i].w)));
      EXPECT_LT(max_diff, 2e-5) << "focus " << focus << " sampling " << int(k);
      EXPECT_GT(r.stats.kernel_fetches, 0u);  // the blur really ran
    }
  }
}

}  // namespace
}  // namespace fdvr::stability
