// Stiff media: extinction times step from 1e-4 to 1e4. Per-step opacity stays in [0, 1]; a homogeneous medium
// composites to the closed form exp(-sigma L) at any step (the ray caster samples each clipped segment at its
// midpoint with its exact length, so the lengths add up to L); a layered medium converges with the order of the
// midpoint rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "kernels/raycast.h"
#include "stability_util.h"

namespace fdvr::stability {
namespace {

const std::vector<double> kStiffness = {1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1e3, 1e4};  // sigma * step

TEST(StiffMedia, PerStepOpacityIsInUnitIntervalAndExact) {
  // Expected: a = 1 - exp(-sigma ds) to float precision for every sigma ds, never above 1, never NaN.
  for (double x : kStiffness) {
    const double sigma = 2.0;
    TransferTable t = constant_sigma_table(sigma);
    const double s = table_sigma_at(t, 1.f);
    const float ds = float(x / s);
    Sample smp = classify(t.view(), 1.f, ds);
    const double expected = -std::expm1(-s * double(ds));
    EXPECT_GE(smp.a, 0.f) << "sigma*ds=" << x;
    EXPECT_LE(smp.a, 1.f) << "sigma*ds=" << x;
    EXPECT_NEAR(smp.a, expected, 1e-6 * expected + 1e-7) << "sigma*ds=" << x;
  }
  // The cap: an opacity of exactly 1 is sigma = kMaxSigma, finite, and a step of any length gives a = 1.
  TransferTable opaque = constant_sigma_table(INFINITY);
  EXPECT_EQ(table_sigma_at(opaque, 1.f), double(kMaxSigma));
  // Any step longer than ~1e-28 mm (sigma ds > 100) is then exactly opaque.
  for (float ds : {1e-20f, 1e-6f, 1.f, 1e6f}) EXPECT_EQ(classify(opaque.view(), 1.f, ds).a, 1.f) << ds;
}

TEST(StiffMedia, HomogeneousSlabMatchesClosedFormAtAnyStep) {
  // A 4x4x16 box of 4 mm voxels: the axial ray crosses L = 64 mm. Expected: alpha = 1 - exp(-sigma L) and
  // colour = alpha * material colour, within float rounding, for every stiffness and step.
  Volume v = box_volume({4, 4, 16}, {4, 4, 4});
  const double L = 64.0;
  for (float step : {0.05f, 0.5f, 5.f, 50.f}) {
    for (double x : kStiffness) {
      TransferTable t = constant_sigma_table(x / step, {0.25f, 0.5f, 1.f});
      const double s = table_sigma_at(t, 1.f);
      RenderParams p = camera_params(v, {0, 0, -500}, {0, 0, 1}, 10.f, 1, 1, step);
      Rendered r = render_cpu(v, t, p);
      ASSERT_EQ(count_bad_pixels(r.image), 0u);
      const Vec4 c = r.image.pixels[0];
      const double expected = -std::expm1(-s * L);
      const double tol = float_model_tolerance(s, L / step + 2, 532);
      EXPECT_NEAR(c.w, expected, tol) << "step " << step << " sigma*step " << x;
      EXPECT_NEAR(c.x, 0.25 * expected, tol) << "step " << step << " sigma*step " << x;
      EXPECT_NEAR(c.z, expected, tol) << "step " << step << " sigma*step " << x;
    }
  }
}

TEST(StiffMedia, HomogeneousCubeEveryPixelMatchesItsChord) {
  // Every ray of a 24x24 view of a 16^3 cube, entering through any face: alpha = 1 - exp(-sigma * chord).
  Volume v = box_volume({16, 16, 16}, {1, 1, 1});
  TransferTable t = constant_sigma_table(0.1);
  const double s = table_sigma_at(t, 1.f);
  RenderParams p = camera_params(v, {30, 20, -60}, {-30, -20, 60}, 25.f, 24, 24, 0.3f);
  Rendered r = render_cpu(v, t, p);
  ASSERT_EQ(count_bad_pixels(r.image), 0u);
  const double o[3] = {30, 20, -60};
  int hits = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x) {
      double d[3];
      pixel_direction(p, x, y, d);
      const double chord = chord_mm(v, o, d);
      hits += chord > 0;
      EXPECT_NEAR(r.image.at(x, y).w, -std::expm1(-s * chord), 2e-5) << x << "," << y << " chord " << chord;
    }
  EXPECT_GT(hits, 100);  // the view really sees the cube
}

// A layered medium: 16 layers of 1 mm along z with values in [0, 1]; extinction linear in the value
// (s0 at 0, s1 at 1), so along any ray the extinction is the trilinear interpolant: piecewise linear in depth
// with kinks at the voxel centres. Its integral is exact by the trapezoid rule per voxel interval.
const float kLayers[16] = {0, 0, 1, 1, 1, 0.25f, 0.25f, 0, 1, 0, 0, 0.5f, 0.5f, 1, 1, 0};

Volume layered_volume() {
  Volume v = box_volume({8, 8, 16}, {8, 8, 1});
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) v.voxels[v.index(i, j, k)] = kLayers[k];
  return v;
}

TransferTable linear_sigma_table(float s0, float s1) {
  TransferTable t;
  t.v0 = 0.f;
  t.v1 = 1.f;
  t.rgb_sigma = {{1, 1, 1, s0}, {1, 1, 1, s1}};
  t.blur = {1, 1};
  t.material = {1, 1};
  return t;
}

// Integral of the extinction over the volume's whole depth (mm), along z.
double layered_optical_depth_z(double s0, double s1) {
  auto sigma = [&](double v) { return s0 + (s1 - s0) * v; };
  double sum = 0.5 * sigma(kLayers[0]) + 0.5 * sigma(kLayers[15]);  // clamped half voxels at both faces
  for (int k = 0; k < 15; ++k) sum += 0.5 * (sigma(kLayers[k]) + sigma(kLayers[k + 1]));
  return sum;  // 1 mm voxels
}

// RMS over a 32x32 view (per-pixel jitter on, so the kinks fall at all phases of the step) of the alpha error.
double layered_rms_error(float step, float s0, float s1, double* max_alpha = nullptr) {
  Volume v = layered_volume();
  TransferTable t = linear_sigma_table(s0, s1);
  // Close to the camera (t <= 40 mm), so the float model's per-step length error (~ulp(t)) stays far below
  // the midpoint rule's.
  RenderParams p = camera_params(v, {0, 0, -30}, {0, 0, 1}, 10.f, 32, 32, step);
  p.jitter = true;
  Rendered r = render_cpu(v, t, p);
  EXPECT_EQ(count_bad_pixels(r.image), 0u);
  const double tau_z = layered_optical_depth_z(s0, s1);
  double sum = 0.0, amax = 0.0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      double d[3];
      pixel_direction(p, x, y, d);
      const double expected = -std::expm1(-tau_z / d[2]);
      const double e = double(r.image.at(x, y).w) - expected;
      if (max_alpha == nullptr && std::getenv("FOCUSDVR_STABILITY_VERBOSE")) std::printf("%d %d %.3e\n", x, y, e);
      sum += e * e;
      amax = std::max(amax, double(r.image.at(x, y).w));
    }
  if (max_alpha) *max_alpha = amax;
  return std::sqrt(sum / 1024.0);
}

// A graded medium for the convergence order: 800 layers of 0.01 mm with the value (z / 8 mm)^2, so the
// extinction s1 (z / L)^2 is smooth at the scale of the steps (its kinks are 0.01 mm apart). The midpoint rule
// then errs by h^2 / 24 * integral of sigma'' = h^2 s1 / (12 L) in optical depth: order 2.
double graded_rms_error(float step) {
  const int n = 800;
  const double L = 8.0, s1 = 0.5, dz = 0.01;
  Volume v = box_volume({2, 2, n}, {50, 50, float(dz)});
  std::vector<double> val(n);
  for (int k = 0; k < n; ++k) {
    val[k] = std::pow((k + 0.5) * dz / L, 2.0);
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) v.voxels[v.index(i, j, k)] = float(val[k]);
  }
  TransferTable t = linear_sigma_table(0.f, float(s1));
  // The trilinear interpolant's exact integral: trapezoids between voxel centres, clamped half voxels at the faces.
  double tau_z = 0.5 * dz * (val[0] + val[n - 1]);
  for (int k = 0; k + 1 < n; ++k) tau_z += 0.5 * dz * (val[k] + val[k + 1]);
  tau_z *= s1;
  RenderParams p = camera_params(v, {0, 0, -10}, {0, 0, 1}, 10.f, 32, 32, step);
  p.jitter = true;
  Rendered r = render_cpu(v, t, p);
  EXPECT_EQ(count_bad_pixels(r.image), 0u);
  double sum = 0.0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      double d[3];
      pixel_direction(p, x, y, d);
      const double e = double(r.image.at(x, y).w) + std::expm1(-tau_z / d[2]);
      sum += e * e;
    }
  return std::sqrt(sum / 1024.0);
}

TEST(StiffMedia, GradedMediumConvergesWithSecondOrder) {
  // Expected order 2; the observed orders from steps 0.8, 0.4, 0.2 mm must lie in [1.7, 2.3], and the error
  // near the prediction T h^2 s1 / (12 L) (T ~ e^-1.33, the transmittance).
  const double e1 = graded_rms_error(0.8f), e2 = graded_rms_error(0.4f), e3 = graded_rms_error(0.2f);
  const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
  std::printf("graded medium: rms alpha error %.3e %.3e %.3e, observed orders %.2f %.2f\n", e1, e2, e3, p1, p2);
  EXPECT_GE(p1, 1.7);
  EXPECT_LE(p1, 2.3);
  EXPECT_GE(p2, 1.7);
  EXPECT_LE(p2, 2.3);
  const double predicted = std::exp(-0.5 * 8.0 / 3.0) * 0.4 * 0.4 * 0.5 / (12.0 * 8.0);
  EXPECT_GT(e2, 0.5 * predicted);
  EXPECT_LT(e2, 2.0 * predicted);
}

TEST(StiffMedia, LayeredMediumStaysBoundedAtEveryStiffness) {
  // Expected: alpha in [0, 1] everywhere; at sigma*step >= 100 in the dense layers the composite is opaque
  // (alpha = 1 to float precision); at 1e-4 it is transparent to within the closed form.
  const float step = 0.25f;
  for (double x : kStiffness) {
    const float s1 = float(x / step), s0 = 0.01f * s1;
    double amax = 0.0;
    const double rms = layered_rms_error(step, s0, s1, &amax);
    EXPECT_LE(amax, 1.0);
    const double tau = layered_optical_depth_z(s0, s1);
    EXPECT_LT(rms, 1e-3 + 1e-3 * (1 - std::exp(-tau))) << "sigma*step " << x;
  }
}

}  // namespace
}  // namespace fdvr::stability
