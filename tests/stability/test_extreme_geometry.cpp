// Extreme geometry: degenerate and huge volumes, 100:1 spacing, the camera inside, rays on faces and grazing
// edges, fields of view of 1 and 170 degrees, 1x1 and 7680x4320 images, int16 extremes, NaN/Inf voxels and
// all-transparent and all-opaque TFs. Each: no NaN/Inf, values in [0, 1], and a stated expected result.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "platform/io/volume_io.h"
#include "stability_util.h"

namespace fdvr::stability {
namespace {

// Expected for a homogeneous volume: every pixel's alpha is 1 - exp(-sigma * chord), within the float model's
// bound (stability_util.h) plus `tol` for ill-conditioned (grazing) rays.
void expect_matches_chords(const Volume& v, const TransferTable& t, const RenderParams& p, double tol,
                           int* hits_out = nullptr) {
  Rendered r = render_cpu(v, t, p);
  ASSERT_EQ(count_bad_pixels(r.image), 0u);
  const double s = table_sigma_at(t, 1.f);
  const double o[3] = {p.camera.position.x, p.camera.position.y, p.camera.position.z};
  int hits = 0;
  for (int y = 0; y < p.camera.height; ++y)
    for (int x = 0; x < p.camera.width; ++x) {
      double d[3];
      pixel_direction(p, x, y, d);
      double t_exit = 0.0;
      const double chord = chord_mm(v, o, d, &t_exit);
      hits += chord > 0;
      const double bound = tol + float_model_tolerance(s, chord / p.step_mm + 2.0, t_exit);
      ASSERT_NEAR(r.image.at(x, y).w, -std::expm1(-s * chord), bound) << "pixel " << x << "," << y << " chord " << chord;
    }
  if (hits_out) *hits_out = hits;
}

TEST(ExtremeGeometry, SingleVoxelVolume) {
  // 1x1x1 voxel of 2 mm: the axial ray crosses 2 mm; the view sees the voxel as a small square.
  Volume v = box_volume({1, 1, 1}, {2, 2, 2});
  TransferTable t = constant_sigma_table(0.5);
  int hits = 0;
  expect_matches_chords(v, t, camera_params(v, {0, 0, -20}, {0, 0, 1}, 20.f, 17, 17, 0.1f), 2e-5, &hits);
  EXPECT_GT(hits, 0);
  Rendered r = render_cpu(v, t, camera_params(v, {0, 0, -20}, {0, 0, 1}, 20.f, 1, 1, 0.1f));
  EXPECT_NEAR(r.image.pixels[0].w, -std::expm1(-table_sigma_at(t, 1.f) * 2.0),
              float_model_tolerance(table_sigma_at(t, 1.f), 22, 21));
}

TEST(ExtremeGeometry, OneVoxelThickVolume) {
  // 1x32x32: through the thin axis the chord is one voxel (1 mm), along the slab 32 mm.
  Volume v = box_volume({1, 32, 32}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.05);
  expect_matches_chords(v, t, camera_params(v, {-50, 0, 0}, {1, 0, 0}, 40.f, 24, 24, 0.05f), 2e-5);
  expect_matches_chords(v, t, camera_params(v, {0, 0.1f, -80}, {0, 0, 1}, 5.f, 16, 16, 0.5f), 2e-5);
}

TEST(ExtremeGeometry, WideFlatVolume) {
  // 2048x2048x4 (64 MiB of floats): the axial chords are 4 voxels of 0.5 mm; a view along the flat axis too.
  Volume v = box_volume({2048, 2048, 4}, {0.5f, 0.5f, 0.5f});
  TransferTable t = constant_sigma_table(0.8);
  expect_matches_chords(v, t, camera_params(v, {0, 0, -100}, {0, 0, 1}, 30.f, 32, 32, 0.1f), 2e-5);
  expect_matches_chords(v, t, camera_params(v, {-700, 3, 0.2f}, {1, 0, 0}, 1.f, 8, 8, 2.f), 1e-4);
}

TEST(ExtremeGeometry, SpacingRatio100To1) {
  // 0.1 mm in-plane, 10 mm between slices: chords of 1.6 mm across and 40 mm along.
  Volume v = box_volume({16, 16, 4}, {0.1f, 0.1f, 10.f});
  TransferTable t = constant_sigma_table(0.05);
  expect_matches_chords(v, t, camera_params(v, {0, 0, -100}, {0, 0, 1}, 1.f, 16, 16, 0.01f), 2e-5);
  expect_matches_chords(v, t, camera_params(v, {-30, 0.05f, 3}, {1, 0, 0}, 2.f, 16, 16, 0.01f), 2e-5);
  expect_matches_chords(v, t, camera_params(v, {20, 15, -60}, {-20, -15, 60}, 10.f, 16, 16, 0.05f), 5e-5);
}

TEST(ExtremeGeometry, CameraInsideVolume) {
  // From the centre of a 20 mm cube every ray starts at the camera: the central chord is 10 mm, and rays
  // behind the lens never count (t >= 0).
  Volume v = box_volume({20, 20, 20}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.2);
  expect_matches_chords(v, t, camera_params(v, {0, 0, 0}, {0, 0, 1}, 90.f, 21, 21, 0.1f), 3e-5);
  Rendered r = render_cpu(v, t, camera_params(v, {0, 0, 0}, {0, 0, 1}, 90.f, 1, 1, 0.1f));
  EXPECT_NEAR(r.image.pixels[0].w, -std::expm1(-table_sigma_at(t, 1.f) * 10.0), float_model_tolerance(0.2, 102, 10));
}

TEST(ExtremeGeometry, RaysParallelToFacesAndGrazingEdges) {
  // Volume faces at +-8 mm. A 1x1 camera's ray is exactly the view axis.
  Volume v = box_volume({16, 16, 16}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.1);
  const double full = -std::expm1(-table_sigma_at(t, 1.f) * 16.0);
  auto axial_alpha = [&](float x, float y) {
    return render_cpu(v, t, camera_params(v, {x, y, -40}, {0, 0, 1}, 10.f, 1, 1, 0.25f)).image.pixels[0].w;
  };
  const double tol = float_model_tolerance(0.1, 66, 48);
  // Exactly on a face or an edge (a set of measure zero): either limit is right, the closed box's (full chord)
  // or the open box's (nothing), never anything in between.
  auto full_or_nothing = [&](float a) { return a == 0.f || std::fabs(a - full) <= tol; };
  EXPECT_TRUE(full_or_nothing(axial_alpha(8.f, 0.f))) << axial_alpha(8.f, 0.f);  // on a face
  EXPECT_TRUE(full_or_nothing(axial_alpha(8.f, 8.f))) << axial_alpha(8.f, 8.f);  // along an edge
  EXPECT_NEAR(axial_alpha(7.999f, 0.f), full, tol);  // just inside
  EXPECT_EQ(axial_alpha(8.001f, 0.f), 0.f);             // just outside: nothing at all
  EXPECT_EQ(axial_alpha(8.001f, 8.001f), 0.f);
  // Rays that clip a corner of the box over tiny lengths, and a view whose rays all graze the +x face.
  // Rays at 1/1000 rad to the +x face, entering it anywhere from the front to the back or missing: a float
  // ulp of position moves the entry by 1000 ulp of depth, hence the looser tolerance.
  int hits = 0;
  expect_matches_chords(v, t, camera_params(v, {8.04f, 0, -40}, {-1e-3f, 0.f, 1}, 0.5f, 16, 16, 0.05f), 2e-4, &hits);
  EXPECT_GT(hits, 0);
  EXPECT_LT(hits, 256);
  // A view centred on the silhouette edge x = 8, y = -8 (the face x = 8 is seen, y = -8 is not): the rays on one
  // side clip the box over tiny lengths, the others miss.
  expect_matches_chords(v, t, camera_params(v, {40, 40, -40}, {-32, -48, 40}, 3.f, 16, 16, 0.05f), 2e-5, &hits);
  EXPECT_GT(hits, 0);
  EXPECT_LT(hits, 256);
}

TEST(ExtremeGeometry, FieldOfView1And170Degrees) {
  Volume v = box_volume({12, 12, 12}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.15);
  int hits = 0;
  expect_matches_chords(v, t, camera_params(v, {0, 0, -300}, {0, 0, 1}, 1.f, 24, 24, 0.1f), 2e-5, &hits);
  EXPECT_EQ(hits, 24 * 24);  // 1 degree at 300 mm spans 5.2 mm: all inside the 12 mm face
  expect_matches_chords(v, t, camera_params(v, {0, 0, -7}, {0, 0, 1}, 170.f, 48, 32, 0.1f), 2e-5, &hits);
  EXPECT_GT(hits, 100);
}

TEST(ExtremeGeometry, OnePixelAndEightKImages) {
  Volume v = box_volume({2, 2, 2}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.3);
  const double centre = -std::expm1(-table_sigma_at(t, 1.f) * 2.0);
  Rendered one = render_cpu(v, t, camera_params(v, {0, 0, -10}, {0, 0, 1}, 30.f, 1, 1, 0.1f));
  EXPECT_NEAR(one.image.pixels[0].w, centre, float_model_tolerance(0.3, 22, 11));
  // 7680x4320 (33 M rays) of a tiny volume: cheap, and every pixel finite and in [0, 1]; the centre pixels see
  // the full 2 mm chord, the corners nothing.
  RenderParams p = camera_params(v, {0, 0, -10}, {0, 0, 1}, 60.f, 7680, 4320, 0.1f);
  Rendered big = render_cpu(v, t, p);
  ASSERT_EQ(big.image.width, 7680);
  ASSERT_EQ(big.image.height, 4320);
  EXPECT_EQ(count_bad_pixels(big.image), 0u);
  EXPECT_NEAR(big.image.at(3840, 2160).w, centre, 1e-3);  // 0.008 degrees off axis: the chord is still ~2 mm
  EXPECT_EQ(big.image.at(0, 0).w, 0.f);
  EXPECT_EQ(big.image.at(7679, 4319).w, 0.f);
}

TEST(ExtremeGeometry, Int16ExtremeValues) {
  // Alternating -32768 / 32767 voxels with a TF over the whole int16 range: finite, in [0, 1], and opaque
  // enough to see: the composite of a 16-voxel ray is above 0.
  Volume v = box_volume({16, 16, 16}, {1, 1, 1});
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = (i % 2) ? 32767.f : -32768.f;
  TransferFunction tf;
  tf.units = "raw";
  tf.materials.push_back({"low", {0, 0, 1}, {{-32768.f, 0.2f}, {0.f, 0.0f}}, 1});
  tf.materials.push_back({"high", {1, 0, 0}, {{0.f, 0.0f}, {32767.f, 0.9f}}, 1});
  float lo, hi;
  value_range(v, lo, hi);
  EXPECT_EQ(lo, -32768.f);
  EXPECT_EQ(hi, 32767.f);
  TransferTable t = bake(tf, lo, hi);
  Rendered r = render_cpu(v, t, camera_params(v, {5, 3, -40}, {-5, -3, 40}, 30.f, 32, 32, 0.3f));
  EXPECT_EQ(count_bad_pixels(r.image), 0u);
  EXPECT_GT(r.image.at(16, 16).w, 0.f);
}

TEST(ExtremeGeometry, NanAndInfVoxelsAreSanitized) {
  // Expected: sanitize_voxels replaces every NaN/Inf by the lowest finite value and counts them; the render is
  // then finite. An all-NaN volume becomes all 0.
  Volume v = box_volume({8, 8, 8}, {1, 1, 1});
  v.voxels[3] = std::numeric_limits<float>::quiet_NaN();
  v.voxels[100] = std::numeric_limits<float>::infinity();
  v.voxels[200] = -std::numeric_limits<float>::infinity();
  v.voxels[300] = 0.25f;
  EXPECT_EQ(sanitize_voxels(v), 3u);
  EXPECT_EQ(v.voxels[3], 0.25f);
  EXPECT_EQ(v.voxels[100], 0.25f);
  EXPECT_EQ(v.voxels[200], 0.25f);
  Rendered r = render_cpu(v, constant_sigma_table(0.3), camera_params(v, {0, 0, -30}, {0, 0, 1}, 30.f, 16, 16, 0.2f));
  EXPECT_EQ(count_bad_pixels(r.image), 0u);
  Volume all_nan = box_volume({4, 4, 4}, {1, 1, 1}, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(sanitize_voxels(all_nan), 64u);
  for (float x : all_nan.voxels) EXPECT_EQ(x, 0.f);
}

TEST(ExtremeGeometry, NanVoxelsAreSanitizedAtLoad) {
  // Through the NIfTI exporter and loader: what the loader hands the renderer has no NaN/Inf.
  Volume v = box_volume({6, 5, 4}, {1, 1, 2}, 1.f);
  v.voxels[7] = std::numeric_limits<float>::quiet_NaN();
  v.voxels[9] = std::numeric_limits<float>::infinity();
  const std::string path = (std::filesystem::temp_directory_path() / "focusdvr-stability-nan.nii").string();
  try {
    export_nifti(v, path);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "NIfTI export not available: " << e.what();
  }
  Volume loaded = load_volume(path);
  std::filesystem::remove(path);
  ASSERT_EQ(loaded.voxel_count(), v.voxel_count());
  for (float x : loaded.voxels) ASSERT_TRUE(std::isfinite(x));
}

TEST(ExtremeGeometry, AllTransparentAndAllOpaqueTransferFunctions) {
  Volume v = box_volume({16, 16, 16}, {1, 1, 1});
  RenderParams p = camera_params(v, {10, 5, -40}, {-10, -5, 40}, 40.f, 32, 32, 0.5f);
  p.background = {0.2f, 0.4f, 0.6f, 1.f};
  // All transparent: the image is exactly the background.
  TransferFunction none;
  none.materials.push_back({"none", {1, 1, 1}, {{0.f, 0.f}, {2.f, 0.f}}, 1});
  Rendered clear = render_cpu(v, bake(none, 0.f, 2.f), p);
  for (const Vec4& c : clear.image.pixels) {
    ASSERT_EQ(c.x, 0.2f);
    ASSERT_EQ(c.y, 0.4f);
    ASSERT_EQ(c.z, 0.6f);
    ASSERT_EQ(c.w, 1.f);
  }
  // All opaque (opacity 1 per step): every ray that hits is exactly the material colour with alpha 1; others
  // the background.
  TransferTable opaque = constant_sigma_table(INFINITY, {0.9f, 0.1f, 0.3f});
  Rendered solid = render_cpu(v, opaque, p);
  EXPECT_EQ(count_bad_pixels(solid.image), 0u);
  const double o[3] = {10, 5, -40};
  int hits = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      double d[3];
      pixel_direction(p, x, y, d);
      const Vec4 c = solid.image.at(x, y);
      if (chord_mm(v, o, d) > 1e-3) {
        ++hits;
        EXPECT_FLOAT_EQ(c.x, 0.9f);
        EXPECT_FLOAT_EQ(c.y, 0.1f);
        EXPECT_FLOAT_EQ(c.w, 1.f);
      } else if (chord_mm(v, o, d) == 0.0) {
        EXPECT_EQ(c.x, 0.2f);
      }
    }
  EXPECT_GT(hits, 100);
}

}  // namespace
}  // namespace fdvr::stability
