// Zero-copy presentation for the CUDA backend: the presenter's GL texture registered with CUDA-GL interop,
// written by a kernel straight from a device frame (float RGBA, optionally an accumulation sum scaled by
// 1/frames) with no host round trip. Only built with FOCUSDVR_CUDA.
//
// Status: the renderer (kernels/renderer.h) does not yet expose its device frame, so the kiosk presents
// through read_image() on both backends. The renderer needs e.g.
//   virtual const void* device_frame(float* scale) const;   // float4 sum or frame on the device, and 1/n
// after which Kiosk::render_frame calls CudaGlTexture::write() instead of read_image() + upload().
#pragma once

#if FOCUSDVR_HAVE_CUDA
namespace fdvr {

class CudaGlTexture {
 public:
  explicit CudaGlTexture(unsigned gl_texture);  // registers the texture (cudaGraphicsGLRegisterImage)
  ~CudaGlTexture();
  // Converts w x h float4 pixels at `device_pixels` (times `scale`) to RGBA8 into the texture.
  void write(const void* device_pixels, int w, int h, float scale);

 private:
  void* resource_ = nullptr;  // cudaGraphicsResource_t
};

}  // namespace fdvr
#endif
