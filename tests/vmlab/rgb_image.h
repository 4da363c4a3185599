// 8-bit RGB pictures for the lab's comparisons: QEMU's screendump (binary PPM) and the kiosk's PNG screenshot.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fdvr::vmlab {

struct Rgb8 {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;  // RGB, top row first
};

Rgb8 read_ppm(const std::string& path);  // P6, maxval 255; empty on error
Rgb8 read_png_rgb(const std::string& path);

struct Difference {
  double mean_abs = 0;         // over every channel of every pixel, in 8-bit levels
  int max_abs = 0;
  double fraction_over = 0;    // pixels whose largest channel difference exceeds the threshold
};
Difference compare(const Rgb8& a, const Rgb8& b, int threshold);
double luminance_stddev(const Rgb8& a);
double fraction_brighter(const Rgb8& a, int level);  // pixels with any channel above `level`

}  // namespace fdvr::vmlab
