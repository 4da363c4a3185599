// PSNR and SSIM of the bench against values computed by hand from their definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "app/bench/metrics.h"

namespace fdvr {
namespace {

Image constant(int w, int h, float v) {
  Image img(w, h);
  for (Vec4& c : img.pixels) c = {v, v, v, 1.f};
  return img;
}

TEST(BenchMetrics, PsnrOfKnownErrors) {
  // 0.5 vs 0.6 everywhere: MSE = 0.01, PSNR = 10 log10(1 / 0.01) = 20 dB.
  EXPECT_NEAR(psnr_db(constant(8, 8, 0.5f), constant(8, 8, 0.6f)), 20.0, 1e-5);
  // One channel of one pixel of 100 off by 0.3: MSE = 0.09 / 300 = 3e-4, PSNR = 35.2288 dB.
  Image a = constant(10, 10, 0.2f), b = a;
  b.at(3, 4).y += 0.3f;
  EXPECT_NEAR(mean_squared_error(a, b), 3e-4, 1e-9);
  EXPECT_NEAR(psnr_db(a, b), 10.0 * std::log10(1.0 / 3e-4), 1e-4);
  EXPECT_TRUE(std::isinf(psnr_db(a, a)));
  // Values are clamped to the displayable [0, 1]: 1.5 counts as 1.
  EXPECT_NEAR(mean_squared_error(constant(4, 4, 1.5f), constant(4, 4, 0.f)), 1.0, 1e-12);
  EXPECT_THROW(psnr_db(constant(4, 4, 0.f), constant(5, 4, 0.f)), std::invalid_argument);
}

TEST(BenchMetrics, GaussianWindowWeights) {
  double g[11];
  ssim_gaussian_weights(g);
  double sum = 0;
  for (double w : g) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(g[5] / g[4], std::exp(0.5 / 2.25), 1e-12);  // exp(-x^2 / (2 sigma^2)), sigma = 1.5
}

TEST(BenchMetrics, SsimOfConstantImagesIsTheLuminanceTerm) {
  // No variance: SSIM = (2 a b + C1) / (a^2 + b^2 + C1) with C1 = 1e-4. a = 0.5, b = 0.6: 0.6001 / 0.6101.
  EXPECT_NEAR(ssim(constant(16, 16, 0.5f), constant(16, 16, 0.6f)), 0.6001 / 0.6101, 1e-6);
  EXPECT_NEAR(ssim(constant(16, 16, 0.5f), constant(16, 16, 0.5f)), 1.0, 1e-12);
}

// A checkerboard 0.5 +- d: with separable Gaussian weights g, every window has the local mean 0.5 +- d m with
// m = (sum_i g_i (-1)^i)^2 (sign by the centre's colour) and the variance d^2 (1 - m^2).
Image checker(int n, float d, float gain) {
  Image img(n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float v = 0.5f + gain * d * (((x + y) % 2) ? -1.f : 1.f);
      img.at(x, y) = {v, v, v, 1.f};
    }
  return img;
}

TEST(BenchMetrics, SsimOfScaledCheckerboard) {
  // y = 0.5 + a (x - 0.5): means 0.5 + s d m and 0.5 + s a d m (s = +-1 by window parity), variances v and
  // a^2 v, covariance a v with v = d^2 (1 - m^2). SSIM is the mean of the two parities' values.
  double g[11];
  ssim_gaussian_weights(g);
  double alt = 0;
  for (int i = 0; i < 11; ++i) alt += g[i] * ((i % 2) ? -1.0 : 1.0);
  const double m = alt * alt, d = 0.2, a = 0.5, C1 = 1e-4, C2 = 9e-4;
  const double v = d * d * (1 - m * m);
  double expected = 0;
  for (int s : {1, -1}) {
    double mx = 0.5 + s * d * m, my = 0.5 + s * a * d * m;
    expected += 0.5 * ((2 * mx * my + C1) * (2 * a * v + C2)) / ((mx * mx + my * my + C1) * (v + a * a * v + C2));
  }
  // 32x32: 22x22 windows, 242 of each parity.
  EXPECT_NEAR(ssim(checker(32, float(d), 1.f), checker(32, float(d), float(a))), expected, 1e-5);
  // The negative image (a = -1): structure anti-correlated, SSIM negative.
  EXPECT_LT(ssim(checker(32, float(d), 1.f), checker(32, float(d), -1.f)), -0.9);
}

TEST(BenchMetrics, SsimOfImagesSmallerThanTheWindow) {
  // 4x4 images: one truncated window; identical images still give exactly 1, constants the luminance term.
  EXPECT_NEAR(ssim(constant(4, 4, 0.3f), constant(4, 4, 0.3f)), 1.0, 1e-12);
  EXPECT_NEAR(ssim(constant(4, 4, 0.5f), constant(4, 4, 0.6f)), 0.6001 / 0.6101, 1e-6);
}

}  // namespace
}  // namespace fdvr
