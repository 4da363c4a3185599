#include "rgb_image.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "kernels/image.h"
#include "platform/image/image_io.h"

namespace fdvr::vmlab {

Rgb8 read_ppm(const std::string& path) {
  Rgb8 img;
  std::ifstream f(path, std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  if (!(f >> magic >> w >> h >> maxval) || magic != "P6" || maxval != 255 || w <= 0 || h <= 0) return img;
  f.get();  // the single whitespace after maxval
  img.px.resize(size_t(w) * size_t(h) * 3);
  if (!f.read(reinterpret_cast<char*>(img.px.data()), std::streamsize(img.px.size()))) return {};
  img.width = w;
  img.height = h;
  return img;
}

Rgb8 read_png_rgb(const std::string& path) {
  const Image im = read_png(path);
  Rgb8 img;
  img.width = im.width;
  img.height = im.height;
  img.px.reserve(im.pixels.size() * 3);
  for (const Vec4& p : im.pixels) {
    img.px.push_back(to_u8(p.x));
    img.px.push_back(to_u8(p.y));
    img.px.push_back(to_u8(p.z));
  }
  return img;
}

Difference compare(const Rgb8& a, const Rgb8& b, int threshold) {
  Difference d;
  if (a.width != b.width || a.height != b.height || a.px.empty()) {
    d.mean_abs = 255;
    d.max_abs = 255;
    d.fraction_over = 1;
    return d;
  }
  double sum = 0;
  size_t over = 0;
  for (size_t i = 0; i < a.px.size(); i += 3) {
    int m = 0;
    for (size_t c = 0; c < 3; ++c) {
      const int v = std::abs(int(a.px[i + c]) - int(b.px[i + c]));
      sum += v;
      m = std::max(m, v);
    }
    d.max_abs = std::max(d.max_abs, m);
    if (m > threshold) ++over;
  }
  d.mean_abs = sum / double(a.px.size());
  d.fraction_over = double(over) / double(a.px.size() / 3);
  return d;
}

double luminance_stddev(const Rgb8& a) {
  if (a.px.empty()) return 0;
  double s = 0, s2 = 0;
  const size_t n = a.px.size() / 3;
  for (size_t i = 0; i < a.px.size(); i += 3) {
    const double y = 0.2126 * a.px[i] + 0.7152 * a.px[i + 1] + 0.0722 * a.px[i + 2];
    s += y;
    s2 += y * y;
  }
  const double m = s / double(n);
  return std::sqrt(std::max(0.0, s2 / double(n) - m * m));
}

double fraction_brighter(const Rgb8& a, int level) {
  if (a.px.empty()) return 0;
  size_t k = 0;
  for (size_t i = 0; i < a.px.size(); i += 3)
    if (a.px[i] > level || a.px[i + 1] > level || a.px[i + 2] > level) ++k;
  return double(k) / double(a.px.size() / 3);
}

}  // namespace fdvr::vmlab
