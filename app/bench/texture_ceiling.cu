#include "texture_ceiling.h"

#include <cuda_runtime.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace fdvr {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("texture ceiling: ") + what + ": " + cudaGetErrorString(e));
}

// Non-constant voxels (a hash of the index): zeros or a constant could take a faster path than real data.
template <class T>
__global__ void fill_kernel(T* v, size_t n, float scale) {
  size_t i = size_t(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i >= n) return;
  uint32_t h = uint32_t(i) * 0x9e3779b9u;
  h ^= h >> 15;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  v[i] = T(float(h & 0xffffu) * scale);
}

// Ray (x, y) starts at ((x + 0.5) N / W, (y + 0.5) N / H, 0) and steps 0.5 voxel along a slightly oblique
// direction, so neighbouring threads read neighbouring texels, as full-focus rays through a volume do.
__global__ void march_kernel(cudaTextureObject_t tex, int N, int W, int H, int steps, float* out) {
  const int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= W || y >= H) return;
  const float ox = (float(x) + 0.5f) * float(N) / float(W), oy = (float(y) + 0.5f) * float(N) / float(H);
  const float dx = 0.5f * 0.12f, dy = 0.5f * 0.07f, dz = 0.5f * 0.99f;
  float s0 = 0.f, s1 = 0.f, s2 = 0.f, s3 = 0.f;
  for (int i = 0; i < steps; i += 4) {
    const float f = float(i);
    s0 += tex3D<float>(tex, ox + dx * f, oy + dy * f, 0.5f + dz * f);
    s1 += tex3D<float>(tex, ox + dx * (f + 1.f), oy + dy * (f + 1.f), 0.5f + dz * (f + 1.f));
    s2 += tex3D<float>(tex, ox + dx * (f + 2.f), oy + dy * (f + 2.f), 0.5f + dz * (f + 2.f));
    s3 += tex3D<float>(tex, ox + dx * (f + 3.f), oy + dy * (f + 3.f), 0.5f + dz * (f + 3.f));
  }
  out[size_t(y) * size_t(W) + size_t(x)] = (s0 + s1) + (s2 + s3);
}

template <class T>
TextureCeilingRecord measure(const char* format, int N, int repeats) {
  TextureCeilingRecord r;
  r.format = format;
  r.size = N;
  r.rays_w = r.rays_h = 1024;
  r.steps = 2 * N;  // 0.5-voxel steps across the volume's depth
  const size_t n = size_t(N) * N * N;
  T* lin = nullptr;
  check(cudaMalloc(&lin, n * sizeof(T)), "cudaMalloc");
  const float scale = sizeof(T) == 4 ? 1.f / 65535.f : (sizeof(T) == 2 ? 1.f : 1.f / 257.f);
  fill_kernel<T><<<unsigned((n + 255) / 256), 256>>>(lin, n, scale);
  check(cudaGetLastError(), "fill");
  cudaChannelFormatDesc desc = cudaCreateChannelDesc<T>();
  cudaArray_t array = nullptr;
  cudaExtent ext = make_cudaExtent(size_t(N), size_t(N), size_t(N));
  check(cudaMalloc3DArray(&array, &desc, ext), "cudaMalloc3DArray");
  cudaMemcpy3DParms cp{};
  cp.srcPtr = make_cudaPitchedPtr(lin, size_t(N) * sizeof(T), size_t(N), size_t(N));
  cp.dstArray = array;
  cp.extent = ext;
  cp.kind = cudaMemcpyDeviceToDevice;
  check(cudaMemcpy3D(&cp), "cudaMemcpy3D");
  cudaFree(lin);
  cudaResourceDesc res{};
  res.resType = cudaResourceTypeArray;
  res.res.array.array = array;
  cudaTextureDesc td{};
  td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeClamp;
  td.filterMode = cudaFilterModeLinear;
  td.readMode = sizeof(T) == 4 ? cudaReadModeElementType : cudaReadModeNormalizedFloat;
  cudaTextureObject_t tex = 0;
  check(cudaCreateTextureObject(&tex, &res, &td, nullptr), "cudaCreateTextureObject");
  float* out = nullptr;
  check(cudaMalloc(&out, size_t(r.rays_w) * r.rays_h * sizeof(float)), "cudaMalloc");
  cudaEvent_t a, b;
  cudaEventCreate(&a);
  cudaEventCreate(&b);
  dim3 block(16, 8), grid(unsigned(r.rays_w / 16), unsigned(r.rays_h / 8));
  std::vector<double> ms;
  for (int i = 0; i < repeats + 2; ++i) {  // two warm-ups
    cudaEventRecord(a);
    march_kernel<<<grid, block>>>(tex, N, r.rays_w, r.rays_h, r.steps, out);
    cudaEventRecord(b);
    check(cudaEventSynchronize(b), "march kernel");
    float t = 0.f;
    cudaEventElapsedTime(&t, a, b);
    if (i >= 2) ms.push_back(t);
  }
  cudaEventDestroy(a);
  cudaEventDestroy(b);
  cudaFree(out);
  cudaDestroyTextureObject(tex);
  cudaFreeArray(array);
  std::sort(ms.begin(), ms.end());
  r.ms_min = ms.front();
  r.ms_median = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
  r.samples_per_s = double(r.rays_w) * r.rays_h * r.steps / (r.ms_median * 1e-3);
  return r;
}

}  // namespace

std::vector<TextureCeilingRecord> measure_texture_ceiling(const std::vector<int>& sizes, int repeats, std::string* note) {
  std::vector<TextureCeilingRecord> out;
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess || count == 0) {
    if (note) *note = "texture ceiling skipped: no CUDA device";
    return out;
  }
  for (int N : sizes) {
    out.push_back(measure<uint8_t>("u8", N, repeats));
    out.push_back(measure<uint16_t>("u16", N, repeats));
    out.push_back(measure<float>("f32", N, repeats));
  }
  return out;
}

}  // namespace fdvr
