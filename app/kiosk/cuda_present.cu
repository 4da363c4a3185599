#include "cuda_present.h"

#if defined(__arm__) || defined(__aarch64__)
#include <GLES3/gl3.h>  // cuda_gl_interop.h wants the GL headers first on ARM (Jetson)
#endif
#include <cuda_gl_interop.h>  // on x86 it includes <GL/gl.h> itself
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

namespace fdvr {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string(what) + ": " + cudaGetErrorString(e));
}

// The same rounding as GlPresenter::upload, so both paths show the same bytes.
__device__ unsigned char to_byte(float v) { return v > 0.f ? (v >= 1.f ? 255 : (unsigned char)(v * 255.f + 0.5f)) : 0; }

__global__ void float4_to_rgba8(const float4* src, cudaSurfaceObject_t dst, int w, int h, float scale) {
  const int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= w || y >= h) return;
  const float4 c = src[size_t(y) * w + x];
  const uchar4 o = make_uchar4(to_byte(c.x * scale), to_byte(c.y * scale), to_byte(c.z * scale), 255);
  surf2Dwrite(o, dst, x * int(sizeof(uchar4)), y);
}

}  // namespace

CudaGlTexture::~CudaGlTexture() { release(); }

void CudaGlTexture::release() {
  if (resource_) cudaGraphicsUnregisterResource(static_cast<cudaGraphicsResource_t>(resource_));
  resource_ = nullptr;
  texture_ = 0;
  w_ = h_ = 0;
}

void CudaGlTexture::write(unsigned tex, int w, int h, const void* device_pixels, float scale) {
  if (!device_pixels) throw std::runtime_error("zero-copy present: the renderer has no device frame");
  if (!resource_ || tex != texture_ || w != w_ || h != h_) {
    release();
    cudaGraphicsResource_t r = nullptr;
    check(cudaGraphicsGLRegisterImage(&r, tex, GL_TEXTURE_2D, cudaGraphicsRegisterFlagsSurfaceLoadStore),
          "cudaGraphicsGLRegisterImage");
    resource_ = r;
    texture_ = tex;
    w_ = w;
    h_ = h;
  }
  auto r = static_cast<cudaGraphicsResource_t>(resource_);
  // Default stream, like the renderer: the conversion runs after the frame, and GL sees it after the unmap.
  check(cudaGraphicsMapResources(1, &r, 0), "cudaGraphicsMapResources");
  cudaArray_t array = nullptr;
  cudaError_t e = cudaGraphicsSubResourceGetMappedArray(&array, r, 0, 0);
  cudaSurfaceObject_t surf = 0;
  if (e == cudaSuccess) {
    cudaResourceDesc desc{};
    desc.resType = cudaResourceTypeArray;
    desc.res.array.array = array;
    e = cudaCreateSurfaceObject(&surf, &desc);
  }
  if (e == cudaSuccess) {
    const dim3 block(16, 16), grid((w + 15) / 16, (h + 15) / 16);
    float4_to_rgba8<<<grid, block>>>(static_cast<const float4*>(device_pixels), surf, w, h, scale);
    e = cudaGetLastError();
    cudaDestroySurfaceObject(surf);
  }
  const cudaError_t unmap = cudaGraphicsUnmapResources(1, &r, 0);  // always, so GL gets the texture back
  check(e, "zero-copy conversion (mapped array, surface or kernel)");
  check(unmap, "cudaGraphicsUnmapResources");
}

}  // namespace fdvr
