#include "frame_transfer.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <stdexcept>

#include "kernels/renderer.h"
#include "platform/display/gl_presenter.h"
#include "platform/error.h"

#if FOCUSDVR_HAVE_CUDA
#include "cuda_present.h"
#else
namespace fdvr {
class CudaGlTexture {};  // never made without CUDA; complete so unique_ptr's deleter compiles
}  // namespace fdvr
#endif

namespace fdvr {

PresentMode parse_present_mode(const std::string& t) {
  if (t == "auto") return PresentMode::Auto;
  if (t == "zero-copy") return PresentMode::ZeroCopy;
  if (t == "upload") return PresentMode::Upload;
  throw InputError("present mode \"" + t + "\": expected auto, zero-copy or upload");
}

std::string present_mode_name(PresentMode m) {
  switch (m) {
    case PresentMode::Auto: return "auto";
    case PresentMode::ZeroCopy: return "zero-copy";
    case PresentMode::Upload: return "upload";
  }
  return "?";
}

FrameTransfer::FrameTransfer(PresentMode wanted, const Renderer& renderer) : wanted_(wanted) {
  if (wanted == PresentMode::Upload) return;
#if FOCUSDVR_HAVE_CUDA
  if (renderer.backend() == Backend::Cuda) {
    cuda_ = std::make_unique<CudaGlTexture>();
    zero_copy_ = true;
    return;
  }
  fallback_reason_ = "the renderer is the CPU backend";
#else
  (void)renderer;
  fallback_reason_ = "this build has no CUDA (FOCUSDVR_CUDA=OFF)";
#endif
  if (wanted == PresentMode::ZeroCopy) throw std::runtime_error("--present zero-copy: " + fallback_reason_);
}

FrameTransfer::~FrameTransfer() = default;

double FrameTransfer::transfer(Renderer& renderer, GlPresenter& presenter, int width, int height) {
  const auto t0 = std::chrono::steady_clock::now();
  image_valid_ = false;
#if FOCUSDVR_HAVE_CUDA
  if (zero_copy_) {
    float scale = 0;
    const void* frame = renderer.device_frame(&scale);
    try {
      // The texture follows the image size (adaptive quality changes it). A registered GL image must not be
      // re-specified: unregister first, resize, and write() registers the new storage. (Resizing under the
      // registration corrupted the surface: compute-sanitizer caught out-of-range surface writes in the soak.)
      if (presenter.image_width() != width || presenter.image_height() != height) cuda_->release();
      presenter.ensure_size(width, height);
      cuda_->write(presenter.texture(), width, height, frame, scale);
      return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    } catch (const std::exception& e) {
      if (wanted_ == PresentMode::ZeroCopy) throw;
      zero_copy_ = false;
      cuda_.reset();
      fallback_reason_ = e.what();
      spdlog::warn("zero-copy present unavailable ({}): uploading frames from the host instead", e.what());
    }
  }
#else
  (void)width, (void)height;
#endif
  renderer.read_image(image_);
  image_valid_ = true;
  presenter.upload(image_);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

const Image& FrameTransfer::host_image(Renderer& renderer) {
  if (!image_valid_) {
    renderer.read_image(image_);
    image_valid_ = true;
  }
  return image_;
}

std::string FrameTransfer::describe() const {
  if (zero_copy_) return "zero-copy (CUDA-GL interop)";
  std::string s = "upload (read_image + glTexSubImage2D)";
  if (wanted_ == PresentMode::Auto && !fallback_reason_.empty()) s += "; zero-copy not used: " + fallback_reason_;
  return s;
}

}  // namespace fdvr
