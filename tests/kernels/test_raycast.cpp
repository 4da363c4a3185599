// Design section 1: the full-focus ray caster against closed forms, and its invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "kernels/empty_space.h"
#include "kernels/raycast.h"
#include "render_helpers.h"

namespace fdvr {
namespace {

// A scene of the slab phantom (200 x 200 x 25 mm of value 1) with one white material of extinction sigma.
std::string slab_scene(double sigma, double step_mm) {
  std::ostringstream s;
  s.precision(17);
  double a0 = -std::expm1(-sigma);  // opacity per 1 mm reference step
  s << "[volume]\nsource = \"phantom:slab\"\nphantom_size = 32\n"
    << "[tf]\nunits = \"raw\"\nreference_step_mm = 1.0\n[[tf.material]]\nname = \"slab\"\ncolor = [1.0, 1.0, 1.0]\n"
    << "opacity = [[0.5, " << a0 << "], [1.5, " << a0 << "]]\n"
    << "[camera]\npitch = 60\nyaw = 15\nfov = 20\n"
    << "[quality]\nwidth = 24\nheight = 24\nearly_termination = 1.0\njitter = true\nstep_mm = " << step_mm << "\n";
  return s.str();
}

// Length of a ray inside an axis-aligned box, in double precision, independent of the renderer's code.
double chord(Vec3 o, Vec3 d, Vec3 lo, Vec3 hi) {
  double t0 = 0, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    double inv = 1.0 / double(d[a]);
    double ta = (double(lo[a]) - o[a]) * inv, tb = (double(hi[a]) - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? t1 - t0 : 0.0;
}

TEST(FullFocus, SlabTransmittanceMatchesTheClosedFormForStiffAndThinMedia) {
  for (double sigma_step : {1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1e3}) {
    const double step = 0.5, sigma = sigma_step / step;
    test::Rendered r = test::render_scene(slab_scene(sigma, step));
    const Camera& c = r.params.camera;
    // Slab extent: 32 x 32 x 4 voxels of 6.25 mm, cell-centred around the origin.
    Vec3 lo{-100.f, -100.f, -12.5f}, hi{100.f, 100.f, 12.5f};
    int checked = 0;
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        Vec3 d = c.forward + c.right * ((x + 0.5f - 0.5f * c.width) * c.pixel_pitch) +
                 c.up * ((0.5f * c.height - y - 0.5f) * c.pixel_pitch);
        double L = chord(c.position, normalize(d), lo, hi);
        if (L <= 0.0) continue;
        double expected = 1.0 - std::exp(-sigma * L);
        ASSERT_NEAR(r.image.at(x, y).x, expected, 1e-4) << "sigma*step=" << sigma_step << " pixel " << x << "," << y;
        ++checked;
      }
    EXPECT_GT(checked, 100);
  }
}

TEST(FullFocus, ConvergesAsTheStepShrinks) {
  const std::string sphere = R"(
[volume]
source = "phantom:sphere"
phantom_size = 48
[tf]
units = "raw"
[[tf.material]]
name = "ball"
color = [0.9, 0.8, 0.7]
opacity = [[0.0, 0.0], [1.0, 0.08]]
[quality]
width = 40
height = 40
jitter = false
)";
  test::Rendered ref = test::render_scene(sphere, {"quality.step_mm=0.05"});
  double prev = 1e9;
  for (double step : {4.0, 2.0, 1.0, 0.5}) {
    test::Rendered r = test::render_scene(sphere, {"quality.step_mm=" + std::to_string(step)});
    double e = test::rmse(r.image, ref.image);
    EXPECT_LT(e, prev) << "step " << step;
    prev = e;
  }
  EXPECT_LT(prev, 2e-3);
}

TEST(FullFocus, DeterministicAndFinite) {
  test::Rendered a = test::render_scene(test::kSmallAngio, {"effects.shading=true"});
  test::Rendered b = test::render_scene(test::kSmallAngio, {"effects.shading=true"});
  EXPECT_TRUE(test::bit_identical(a.image, b.image));
  EXPECT_TRUE(test::all_finite(a.image));
  for (const Vec4& p : a.image.pixels) {
    ASSERT_GE(p.x, 0.f);
    ASSERT_LE(p.x, 1.f + 1e-6f);
  }
}

TEST(FullFocus, CropBoxAndClipPlaneRemoveWhatIsInFront) {
  test::Rendered full = test::render_scene(test::kSmallAngio);
  test::Rendered cropped = test::render_scene(test::kSmallAngio, {"clip.crop_max=[0.5, 1.0, 1.0]"});
  // Cropping half the volume away must change the image; a plane whose kept side lies beyond the volume keeps
  // nothing at all.
  EXPECT_GT(test::rmse(full.image, cropped.image), 0.01);
  std::string plane = std::string(test::kSmallAngio) + "\n[[clip.plane]]\nnormal = [1.0, 0.0, 0.0]\npoint = [1e6, 0.0, 0.0]\n";
  test::Rendered none = test::render_scene(plane);
  for (const Vec4& p : none.image.pixels) ASSERT_EQ(p.x, 0.f) << "a plane beyond the volume keeps nothing";
}

TEST(KernelPoints, LieOnTheNeighbourPixelRaysAndReflectThroughTheSamplePoint) {
  Camera c;
  c.position = {10, -400, 30};
  c.forward = normalize(Vec3{0.1f, 1.f, -0.05f});
  c.right = normalize(cross(c.forward, Vec3{0, 0, 1}));
  c.up = cross(c.right, c.forward);
  c.width = 200;
  c.height = 150;
  c.pixel_pitch = 2.f * std::tan(0.3f) / 200.f;
  auto pixel_dir = [&](float px, float py) {
    return c.forward + c.right * ((px + 0.5f - 0.5f * c.width) * c.pixel_pitch) +
           c.up * ((0.5f * c.height - py - 0.5f) * c.pixel_pitch);
  };
  const int x = 77, y = 41;
  for (int n : {2, 3, 7, 30}) {
    for (float Lp : {50.f, 400.f, 1234.f}) {
      Vec3 A = c.position + pixel_dir(float(x), float(y)) * Lp;  // pixel_dir has unit forward component
      Vec3 pr = c.right * (c.pixel_pitch * Lp), pu = c.up * (c.pixel_pitch * Lp);
      float half = 0.5f * float(n - 1);
      for (int e = 0; e < n * n; ++e) {
        Vec3 off = kernel_offset(e, n, 1.f / float(n), pr, pu);
        Vec3 C = A + off, E = A - off;
        Vec3 dn = pixel_dir(float(x) + float(e / n) - half, float(y) + float(e % n) - half);
        Vec3 onray = c.position + dn * Lp;  // the neighbour ray at the same camera depth
        ASSERT_LT(length(C - onray), 1e-3f * Lp) << "n=" << n << " e=" << e;
        ASSERT_NEAR(dot(C - c.position, c.forward), Lp, 1e-3f * Lp) << "kernel plane parallel to the image plane";
        Vec3 mid = (C + E) * 0.5f;
        ASSERT_LT(length(mid - A), 1e-4f * Lp) << "E' is the point reflection of C' through A'";
      }
    }
  }
}

}  // namespace
}  // namespace fdvr

namespace fdvr {
namespace {

TEST(EmptySpaceSkipping, BrickRangesAreTheMinAndMaxOverEachBrickAndItsApron) {
  // Dims that are not multiples of the brick size, and values that differ at every voxel, so a brick that misses
  // one apron row or column (or reads one too many) shows.
  Volume v;
  v.dims = {37, 29, 21};
  allocate_voxels(v);
  uint32_t h = 12345u;
  for (float& x : v.voxels) h = h * 1664525u + 1013904223u, x = float(h >> 8) / float(1 << 24) * 2000.f - 1000.f;
  EmptySpaceMap map;
  map.build_minmax(v, 0.25f);
  const Int3 b = map.bricks();
  ASSERT_EQ(b.x, 5);
  ASSERT_EQ(b.y, 4);
  ASSERT_EQ(b.z, 3);
  for (int bz = 0; bz < b.z; ++bz)
    for (int by = 0; by < b.y; ++by)
      for (int bx = 0; bx < b.x; ++bx) {
        float lo = 1e30f, hi = -1e30f;
        for (int k = std::max(0, bz * kBrickSize - 1); k <= std::min(v.dims.z - 1, (bz + 1) * kBrickSize); ++k)
          for (int j = std::max(0, by * kBrickSize - 1); j <= std::min(v.dims.y - 1, (by + 1) * kBrickSize); ++j)
            for (int i = std::max(0, bx * kBrickSize - 1); i <= std::min(v.dims.x - 1, (bx + 1) * kBrickSize); ++i)
              lo = std::min(lo, v.at(i, j, k)), hi = std::max(hi, v.at(i, j, k));
        const size_t at = (size_t(bz) * size_t(b.y) + size_t(by)) * size_t(b.x) + size_t(bx);
        EXPECT_EQ(map.brick_min()[at], lo - 0.25f) << bx << " " << by << " " << bz;
        EXPECT_EQ(map.brick_max()[at], hi + 0.25f) << bx << " " << by << " " << bz;
      }
}

TEST(EmptySpaceSkipping, NeverChangesADeterministicImage) {
  // Every skipped sample has opacity exactly 0, so full focus and the full kernel are bit-identical with and without
  // skipping (the stochastic methods draw their permutations on fewer steps, so only their statistics agree).
  for (std::vector<std::string> o : {std::vector<std::string>{"effects.shading=true"},
                                     {"effects.dof=\"full-kernel\"", "lens.aperture_mm=60"},
                                     {"effects.dof=\"full-kernel\"", "lens.aperture_mm=0", "effects.tfbb=true"},
                                     {"clip.crop_min=[0.2, 0.1, 0.3]"}}) {
    std::vector<std::string> on = o, off = o;
    off.push_back("quality.empty_space_skipping=false");
    test::Rendered a = test::render_scene(test::kSmallAngio, on), b = test::render_scene(test::kSmallAngio, off);
    EXPECT_TRUE(test::bit_identical(a.image, b.image)) << o[0];
    EXPECT_LE(a.stats.steps, b.stats.steps) << o[0];
    // Without blur it must skip a lot on the phantom (with a wide aperture the blur reach may cover everything).
    if (o[0].find("full-kernel") == std::string::npos) {
      EXPECT_LT(a.stats.steps, b.stats.steps * 3 / 4) << "skipping must skip empty space (" << o[0] << ")";
    }
  }
}

TEST(EmptySpaceSkipping, StochasticStatisticsAreUnchanged) {
  std::vector<std::string> o = {"effects.dof=\"stochastic\"", "lens.aperture_mm=60"};
  std::vector<std::string> gt = {"effects.dof=\"full-kernel\"", "lens.aperture_mm=60"};
  Image truth = test::render_scene(test::kSmallAngio, gt).image;
  Image on = test::render_scene(test::kSmallAngio, o, Backend::Cpu, 16).image;
  o.push_back("quality.empty_space_skipping=false");
  Image off = test::render_scene(test::kSmallAngio, o, Backend::Cpu, 16).image;
  EXPECT_NEAR(test::rmse(on, truth), test::rmse(off, truth), 0.15 * test::rmse(off, truth));
}

}  // namespace
}  // namespace fdvr

namespace fdvr {
namespace {

TEST(Downsample, BoxAveragesAndKeepsTheGeometry) {
  Volume v;
  v.dims = {5, 4, 3};
  v.index_to_patient.A = Mat3{{{0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 2.f}}};
  v.index_to_patient.t = {10, 20, 30};
  v.voxels.resize(v.voxel_count());
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) v.voxels[v.index(i, j, k)] = float(i + 10 * j + 100 * k);
  Volume r = downsample(v, 2);
  ASSERT_EQ(r.dims.x, 3);
  ASSERT_EQ(r.dims.y, 2);
  ASSERT_EQ(r.dims.z, 2);
  // Block (0,0,0) averages i in {0,1}, j in {0,1}, k in {0,1}: 0.5 + 5 + 50.
  EXPECT_FLOAT_EQ(r.at(0, 0, 0), 55.5f);
  // The edge block in i holds only i = 4; in k only k = 2.
  EXPECT_FLOAT_EQ(r.at(2, 1, 1), 4.f + 25.f + 200.f);
  // Reduced voxel j is centred on original index 2j + 0.5: the same patient point.
  Vec3 a = r.index_to_patient.point({1, 1, 1}), b = v.index_to_patient.point({2.5f, 2.5f, 2.5f});
  EXPECT_NEAR(length(a - b), 0.f, 1e-5f);
}

TEST(Quantize, SixteenBitCodesAreWithinHalfAQuantumAndSpanTheRange) {
  // The GPU's texture holds these codes; read back normalized they must give each voxel within half a quantum,
  // with the range's ends at codes 0 and 65535 exactly (the empty-space bricks' slack assumes both).
  Volume v;
  v.dims = {101, 7, 3};
  allocate_voxels(v);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = -1024.f + 4095.f * float(std::sin(0.37 * double(i)) * 0.5 + 0.5);
  v.voxels[5] = -1024.f;
  v.voxels[17] = 3071.f;
  std::vector<uint16_t> q;
  quantize_u16(v, -1024.f, 3071.f, q);
  ASSERT_EQ(q.size(), v.voxels.size());
  EXPECT_EQ(q[5], 0);
  EXPECT_EQ(q[17], 65535);
  const double quantum = 4095.0 / 65535.0;
  for (size_t i = 0; i < q.size(); ++i)
    ASSERT_NEAR(-1024.0 + double(q[i]) * quantum, double(v.voxels[i]), 0.5 * quantum + 1e-4) << i;
}

}  // namespace
}  // namespace fdvr
