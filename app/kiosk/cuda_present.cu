#include "cuda_present.h"

#include <GLES3/gl3.h>
#include <cuda_runtime.h>
#include <cuda_gl_interop.h>

#include <stdexcept>
#include <string>

namespace fdvr {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string(what) + ": " + cudaGetErrorString(e));
}

__device__ unsigned char to_byte(float v) { return v > 0.f ? (v >= 1.f ? 255 : (unsigned char)(v * 255.f + 0.5f)) : 0; }

__global__ void float4_to_rgba8(const float4* src, cudaSurfaceObject_t dst, int w, int h, float scale) {
  int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= w || y >= h) return;
  float4 c = src[y * w + x];
  uchar4 o = make_uchar4(to_byte(c.x * scale), to_byte(c.y * scale), to_byte(c.z * scale), 255);
  surf2Dwrite(o, dst, x * int(sizeof(uchar4)), y);
}

}  // namespace

CudaGlTexture::CudaGlTexture(unsigned tex) {
  cudaGraphicsResource_t r = nullptr;
  check(cudaGraphicsGLRegisterImage(&r, tex, GL_TEXTURE_2D, cudaGraphicsRegisterFlagsSurfaceLoadStore),
        "cudaGraphicsGLRegisterImage");
  resource_ = r;
}

CudaGlTexture::~CudaGlTexture() {
  if (resource_) cudaGraphicsUnregisterResource(static_cast<cudaGraphicsResource_t>(resource_));
}

void CudaGlTexture::write(const void* device_pixels, int w, int h, float scale) {
  auto r = static_cast<cudaGraphicsResource_t>(resource_);
  check(cudaGraphicsMapResources(1, &r), "cudaGraphicsMapResources");
  cudaArray_t array = nullptr;
  check(cudaGraphicsSubResourceGetMappedArray(&array, r, 0, 0), "cudaGraphicsSubResourceGetMappedArray");
  cudaResourceDesc desc{};
  desc.resType = cudaResourceTypeArray;
  desc.res.array.array = array;
  cudaSurfaceObject_t surf = 0;
  check(cudaCreateSurfaceObject(&surf, &desc), "cudaCreateSurfaceObject");
  dim3 block(16, 16), grid((w + 15) / 16, (h + 15) / 16);
  float4_to_rgba8<<<grid, block>>>(static_cast<const float4*>(device_pixels), surf, w, h, scale);
  check(cudaGetLastError(), "float4_to_rgba8");
  cudaDestroySurfaceObject(surf);
  check(cudaGraphicsUnmapResources(1, &r), "cudaGraphicsUnmapResources");
}

}  // namespace fdvr
