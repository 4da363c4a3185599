// Zero-copy presentation for the CUDA backend: the presenter's GL texture registered with CUDA-GL interop and
// written by a small kernel straight from the renderer's device frame (Renderer::device_frame: float4 RGBA,
// an accumulation sum times 1/frames), with no host round trip. Only built with FOCUSDVR_CUDA; the GL context
// that owns the texture must be current (on NVIDIA: the EGL device platform, a GLFW window or KMS).
#pragma once

#if FOCUSDVR_HAVE_CUDA
namespace fdvr {

class CudaGlTexture {
 public:
  CudaGlTexture() = default;
  ~CudaGlTexture();
  CudaGlTexture(const CudaGlTexture&) = delete;
  CudaGlTexture& operator=(const CudaGlTexture&) = delete;

  // Converts w x h float4 pixels at `device_pixels` (top row first, times `scale`, clamped and rounded as
  // the CPU upload does) into `gl_texture`, whose storage must be w x h GL_RGBA8. The texture is registered
  // (cudaGraphicsGLRegisterImage) at the first call and again when the texture or its size changes. Call
  // release() BEFORE re-specifying the texture's storage (glTexImage2D): CUDA's registration must not outlive
  // the storage it maps. Throws std::runtime_error naming the CUDA call
  // that failed (e.g. when the GL context is not NVIDIA's and cannot be shared).
  void write(unsigned gl_texture, int w, int h, const void* device_pixels, float scale);
  void release();

 private:
  void* resource_ = nullptr;  // cudaGraphicsResource_t
  unsigned texture_ = 0;
  int w_ = 0, h_ = 0;
};

}  // namespace fdvr
#endif
