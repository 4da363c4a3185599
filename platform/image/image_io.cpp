#include "image_io.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#if FOCUSDVR_HAVE_PNG
#include <png.h>
#endif

#include "platform/error.h"

namespace fdvr {

namespace {

bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<FILE, FileCloser>;

void write_pfm(const Image& img, const std::string& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) throw InputError(path + ": cannot open for writing");
  std::fprintf(f.get(), "PF\n%d %d\n-1.0\n", img.width, img.height);  // negative scale: little-endian
  std::vector<float> row(size_t(img.width) * 3);
  for (int y = img.height - 1; y >= 0; --y) {
    for (int x = 0; x < img.width; ++x) {
      const Vec4& c = img.at(x, y);
      row[size_t(x) * 3] = c.x;
      row[size_t(x) * 3 + 1] = c.y;
      row[size_t(x) * 3 + 2] = c.z;
    }
    if (std::fwrite(row.data(), sizeof(float), row.size(), f.get()) != row.size())
      throw InputError(path + ": write failed (disk full?)");
  }
}

}  // namespace

unsigned char to_u8(float v) {
  if (!(v > 0.f)) return 0;
  if (v >= 1.f) return 255;
  return (unsigned char)(v * 255.f + 0.5f);
}

bool png_supported() { return FOCUSDVR_HAVE_PNG != 0; }

void write_image(const Image& img, const std::string& path, bool with_alpha) {
  if (ends_with(path, ".pfm")) return write_pfm(img, path);
  if (!ends_with(path, ".png")) throw InputError(path + ": unknown image type (use .png or .pfm)");
#if FOCUSDVR_HAVE_PNG
  // Write to a temporary name and rename, so a crash never leaves a half-written image under the real name.
  const std::string tmp = path + ".part";
  {
    File f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw InputError(path + ": cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) throw InputError(path + ": libpng could not start");
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      throw InputError(path + ": libpng failed while writing");
    }
    png_init_io(png, f.get());
    const int channels = with_alpha ? 4 : 3;
    png_set_IHDR(png, info, png_uint_32(img.width), png_uint_32(img.height), 8,
                 with_alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    std::vector<unsigned char> row(size_t(img.width) * size_t(channels));
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const Vec4& c = img.at(x, y);
        unsigned char* px = &row[size_t(x) * size_t(channels)];
        px[0] = to_u8(c.x);
        px[1] = to_u8(c.y);
        px[2] = to_u8(c.z);
        if (with_alpha) px[3] = to_u8(c.w);
      }
      png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(f.get()) != 0) throw InputError(path + ": write failed (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path + ": cannot rename the finished image into place");
#else
  (void)with_alpha;
  throw InputError(path + ": this build has no PNG support (libpng not found); write a .pfm image instead");
#endif
}

Image read_png(const std::string& path) {
#if FOCUSDVR_HAVE_PNG
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str())) throw InputError(path + ": not a readable PNG: " + im.message);
  im.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, buf.data(), 0, nullptr)) throw InputError(path + ": " + im.message);
  Image out(int(im.width), int(im.height));
  for (size_t i = 0; i < out.pixels.size(); ++i)
    out.pixels[i] = {buf[i * 4] / 255.f, buf[i * 4 + 1] / 255.f, buf[i * 4 + 2] / 255.f, buf[i * 4 + 3] / 255.f};
  return out;
#else
  throw InputError(path + ": this build has no PNG support");
#endif
}

}  // namespace fdvr
