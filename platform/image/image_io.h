// Writing and reading rendered images: 8-bit PNG through libpng (what people look at) and float PFM
// (what tools compare). Errors throw InputError naming the file.
#pragma once

#include <string>

#include "kernels/image.h"

namespace fdvr {

// By extension: .png (8-bit RGB, or RGBA with `with_alpha`) or .pfm (float RGB, bottom row first as the format says).
void write_image(const Image& image, const std::string& path, bool with_alpha = false);
Image read_png(const std::string& path);
bool png_supported();

// Linear [0, 1] float to 8 bits with rounding; NaN maps to 0 (never happens in a correct image).
unsigned char to_u8(float v);

}  // namespace fdvr
