// A float RGBA image, row-major, top row first.
#pragma once

#include <vector>

#include "common.h"

namespace fdvr {

struct Image {
  int width = 0, height = 0;
  std::vector<Vec4> pixels;
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h)) {}
  Vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const Vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

}  // namespace fdvr
