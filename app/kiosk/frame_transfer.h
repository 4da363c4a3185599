// How a rendered frame gets into the presenter's texture, the one step between Renderer and GlPresenter:
//   zero-copy  CUDA backend: the device frame is converted into the GL texture through CUDA-GL interop
//              (cuda_present.h); no host round trip per frame.
//   upload     any backend: Renderer::read_image, then GlPresenter::upload (glTexSubImage2D).
// `auto` takes zero-copy when the renderer is CUDA and the build has it, and falls back to upload (once, with
// a warning) when the GL context cannot be shared with CUDA (e.g. Mesa's EGL on a machine that has a GPU).
// An explicit `zero-copy` that cannot work is an error instead, so a measurement never silently measures the
// other path.
#pragma once

#include <memory>
#include <string>

#include "kernels/image.h"

namespace fdvr {

class Renderer;
class GlPresenter;
class CudaGlTexture;

enum class PresentMode { Auto, ZeroCopy, Upload };
PresentMode parse_present_mode(const std::string& text);  // auto | zero-copy | upload; InputError otherwise
std::string present_mode_name(PresentMode m);

class FrameTransfer {
 public:
  // Throws std::runtime_error when `wanted` is ZeroCopy and the renderer or the build cannot do it.
  FrameTransfer(PresentMode wanted, const Renderer& renderer);
  ~FrameTransfer();

  // Puts the renderer's current image (width x height, the frame's camera size) into the presenter's
  // texture. Returns the host milliseconds the step took (readback and upload, or map, convert and unmap).
  double transfer(Renderer& renderer, GlPresenter& presenter, int width, int height);
  // The current image on the host: on the upload path the one just uploaded, on the zero-copy path read back
  // on demand (only when a frame or snapshot is saved).
  const Image& host_image(Renderer& renderer);
  bool zero_copy() const { return zero_copy_; }
  std::string describe() const;  // "zero-copy (CUDA-GL interop)" or "upload (read_image + glTexSubImage2D)"

 private:
  PresentMode wanted_;
  bool zero_copy_ = false;
  std::string fallback_reason_;
  Image image_;
  bool image_valid_ = false;
  std::unique_ptr<CudaGlTexture> cuda_;
};

}  // namespace fdvr
