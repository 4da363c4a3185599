#include "metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fdvr {

namespace {

void check_same_size(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.pixels.size() != b.pixels.size() || a.pixels.empty())
    throw std::invalid_argument("image metrics need two non-empty images of the same size (" +
                                std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
                                std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
}

double channel(const Vec4& c, int ch) {
  float v = ch == 0 ? c.x : (ch == 1 ? c.y : c.z);
  if (!(v >= 0.f)) return 0.0;  // also NaN: an image with NaN is treated as black there
  return v > 1.f ? 1.0 : double(v);
}

}  // namespace

void ssim_gaussian_weights(double out[2 * kSsimRadius + 1]) {
  const double sigma = 1.5;
  double sum = 0.0;
  for (int i = -kSsimRadius; i <= kSsimRadius; ++i) sum += out[i + kSsimRadius] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = 0; i <= 2 * kSsimRadius; ++i) out[i] /= sum;
}

double mean_squared_error(const Image& a, const Image& b) {
  check_same_size(a, b);
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int ch = 0; ch < 3; ++ch) {
      double d = channel(a.pixels[i], ch) - channel(b.pixels[i], ch);
      sum += d * d;
    }
  return sum / (3.0 * double(a.pixels.size()));
}

double psnr_db(const Image& a, const Image& b) {
  double mse = mean_squared_error(a, b);
  if (mse == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(1.0 / mse);
}

double ssim(const Image& a, const Image& b) {
  check_same_size(a, b);
  const double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  double g[2 * kSsimRadius + 1];
  ssim_gaussian_weights(g);
  const int W = a.width, H = a.height, R = kSsimRadius;
  // Window centres: all that fit; for an image smaller than the window, its centre pixel with the
  // Gaussian truncated to the image.
  const bool small = W < 2 * R + 1 || H < 2 * R + 1;
  const int x0 = small ? W / 2 : R, x1 = small ? W / 2 : W - 1 - R;
  const int y0 = small ? H / 2 : R, y1 = small ? H / 2 : H - 1 - R;
  double total = 0.0;
  long count = 0;
  for (int ch = 0; ch < 3; ++ch) {
    for (int cy = y0; cy <= y1; ++cy)
      for (int cx = x0; cx <= x1; ++cx) {
        double wsum = 0, mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
        for (int dy = -R; dy <= R; ++dy) {
          int y = cy + dy;
          if (y < 0 || y >= H) continue;
          for (int dx = -R; dx <= R; ++dx) {
            int x = cx + dx;
            if (x < 0 || x >= W) continue;
            double w = g[dy + R] * g[dx + R];
            double u = channel(a.at(x, y), ch), v = channel(b.at(x, y), ch);
            wsum += w;
            mx += w * u;
            my += w * v;
            xx += w * u * u;
            yy += w * v * v;
            xy += w * u * v;
          }
        }
        mx /= wsum, my /= wsum, xx /= wsum, yy /= wsum, xy /= wsum;
        double vx = std::max(0.0, xx - mx * mx), vy = std::max(0.0, yy - my * my), cxy = xy - mx * my;
        total += ((2 * mx * my + C1) * (2 * cxy + C2)) / ((mx * mx + my * my + C1) * (vx + vy + C2));
        ++count;
      }
  }
  return total / double(count);
}

}  // namespace fdvr
