// Puts a rendered image on the screen: one RGBA8 texture, drawn as a full-screen triangle with linear
// filtering, so an image rendered at a reduced internal resolution is upscaled to the display (adaptive
// quality). The aspect ratio is kept (letterboxed). Needs a current GLES 3 context.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/image.h"

namespace fdvr {

class GlPresenter {
 public:
  GlPresenter();
  ~GlPresenter();
  GlPresenter(const GlPresenter&) = delete;
  GlPresenter& operator=(const GlPresenter&) = delete;

  // CPU path: converts the float image to 8 bits (clamped, rounded as image_io's to_u8) and uploads it.
  void upload(const Image& image);
  // Uploads w x h RGBA8 pixels as they are (top row first), e.g. frames kept by the kiosk's rocking cache.
  void upload_rgba8(const std::uint8_t* rgba, int w, int h);
  // Makes the texture w x h (reallocating only when the size changes), e.g. before CUDA writes into it.
  void ensure_size(int w, int h);
  unsigned texture() const { return texture_; }
  int image_width() const { return w_; }
  int image_height() const { return h_; }

  // Clears `framebuffer` to black and draws the image fitted into fb_w x fb_h.
  void draw(unsigned framebuffer, int fb_w, int fb_h);
  // The same, fitted into the rectangle (x, y, w, h) of the framebuffer, top-left origin (the rest black): a
  // region of the screen that other things surround but do not cover (the reader study's image).
  void draw(unsigned framebuffer, int fb_w, int fb_h, int x, int y, int w, int h);

 private:
  unsigned texture_ = 0, program_ = 0, vao_ = 0;
  int w_ = 0, h_ = 0;
  std::vector<std::uint8_t> staging_;
};

}  // namespace fdvr
