// The CUDA backend: the shared ray caster with the volume in a 3D texture (hardware trilinear filtering,
// clamp addressing), one thread per pixel, frames timed with CUDA events, accumulation on the device.
#include <cuda_runtime.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "cuda_backend.h"
#include "raycast.h"
#include "renderer.h"
#include "sampling_tables.h"
#include "variant_dispatch.h"

namespace fdvr {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

struct CudaSampler {
  cudaTextureObject_t tex = 0;
  float scale = 1.f;  // 1 / downsampling factor when the volume did not fit (see downsample())
  FDVR_HD float sample(Vec3 p) const {
#ifdef __CUDA_ARCH__
    return tex3D<float>(tex, (p.x + 0.5f) * scale, (p.y + 0.5f) * scale, (p.z + 0.5f) * scale);
#else
    (void)p;
    return 0.f;  // never called on the host: the host uses CpuSampler
#endif
  }
};

template <KernelSampling K, bool Dof, bool Tfbb, bool Shade>
__global__ void raycast_kernel(RenderParams p, CudaSampler vol, TransferTableView tf, SamplingTables tabs,
                               SkipGridView skip, float4* frame, float4* sum, int accumulate) {
  int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= p.camera.width || y >= p.camera.height) return;
  RayCounters cnt;
  Vec4 c = cast_ray<CudaSampler, K, Dof, Tfbb, Shade, false>(p, vol, tf, tabs, skip, x, y, cnt);
  size_t i = size_t(y) * size_t(p.camera.width) + size_t(x);
  float4 v = make_float4(c.x, c.y, c.z, c.w);
  frame[i] = v;
  if (accumulate) {
    float4 s = sum[i];
    sum[i] = make_float4(s.x + v.x, s.y + v.y, s.z + v.z, s.w + v.w);
  } else {
    sum[i] = v;
  }
}

__global__ void fetch_only_kernel(RenderParams p, CudaSampler vol, float* sink, unsigned long long* steps) {
  int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= p.camera.width || y >= p.camera.height) return;
  uint64_t n = 0;
  float s = cast_ray_fetch_only(p, vol, x, y, n);
  sink[size_t(y) * size_t(p.camera.width) + size_t(x)] = s;
  atomicAdd(steps, (unsigned long long)n);
}

template <class T>
struct DeviceBuffer {
  T* ptr = nullptr;
  size_t count = 0;
  void resize(size_t n) {
    if (n == count) return;
    if (ptr) cudaFree(ptr);
    ptr = nullptr;
    count = 0;
    if (n) check(cudaMalloc(&ptr, n * sizeof(T)), "cudaMalloc");
    count = n;
  }
  void upload(const T* src, size_t n) {
    resize(n);
    check(cudaMemcpy(ptr, src, n * sizeof(T), cudaMemcpyHostToDevice), "upload");
  }
  ~DeviceBuffer() {
    if (ptr) cudaFree(ptr);
  }
};

class CudaRenderer final : public Renderer {
 public:
  CudaRenderer() {
    std::string why;
    if (!cuda_device_present(&why)) throw std::runtime_error("no CUDA device: " + why);
    cudaDeviceProp prop{};
    check(cudaGetDeviceProperties(&prop, 0), "cudaGetDeviceProperties");
    name_ = prop.name;
    HostSamplingTables t = build_sampling_tables(kMaxKernel);
    S_.upload(t.S.data(), t.S.size());
    P_.upload(t.P.data(), t.P.size());
    check(cudaEventCreate(&start_), "cudaEventCreate");
    check(cudaEventCreate(&stop_), "cudaEventCreate");
  }
  ~CudaRenderer() override {
    release_volume();
    cudaEventDestroy(start_);
    cudaEventDestroy(stop_);
  }
  Backend backend() const override { return Backend::Cuda; }
  std::string device_name() const override { return name_; }

  void set_volume(const Volume& full) override {
    release_volume();
    // A volume larger than the GPU's free memory is rendered downsampled (box-averaged 2x, 4x, ...) with a
    // notice, never a failed allocation. FOCUSDVR_GPU_MEMORY_LIMIT_MB caps the memory considered (for tests).
    size_t free_bytes = 0, total_bytes = 0;
    check(cudaMemGetInfo(&free_bytes, &total_bytes), "cudaMemGetInfo");
    if (const char* limit = std::getenv("FOCUSDVR_GPU_MEMORY_LIMIT_MB"))
      free_bytes = std::min(free_bytes, size_t(std::strtoull(limit, nullptr, 10)) << 20);
    const size_t budget = free_bytes / 10 * 8;  // headroom for frame buffers and tables
    int factor = 1;
    while (factor < 64 && full.voxel_count() / (size_t(factor) * factor * factor) * sizeof(float) > budget) factor *= 2;
    Volume reduced;
    if (factor > 1) {
      reduced = downsample(full, factor);
      std::fprintf(stderr, "focusdvr: notice: %s (%dx%dx%d, %.0f MiB) does not fit the GPU's %.0f MiB free; "
                   "rendering it downsampled %dx (%dx%dx%d)\n", full.source.c_str(), full.dims.x, full.dims.y,
                   full.dims.z, double(full.voxel_count() * sizeof(float)) / 1048576.0, double(free_bytes) / 1048576.0,
                   factor, reduced.dims.x, reduced.dims.y, reduced.dims.z);
    }
    const Volume& v = factor > 1 ? reduced : full;
    sampler_.scale = 1.f / float(factor);
    downsampled_ = factor;
    cudaChannelFormatDesc desc = cudaCreateChannelDesc<float>();
    cudaExtent ext = make_cudaExtent(size_t(v.dims.x), size_t(v.dims.y), size_t(v.dims.z));
    check(cudaMalloc3DArray(&array_, &desc, ext), "cudaMalloc3DArray (volume larger than GPU memory?)");
    cudaMemcpy3DParms cp{};
    cp.srcPtr = make_cudaPitchedPtr(const_cast<float*>(v.voxels.data()), size_t(v.dims.x) * sizeof(float),
                                    size_t(v.dims.x), size_t(v.dims.y));
    cp.dstArray = array_;
    cp.extent = ext;
    cp.kind = cudaMemcpyHostToDevice;
    check(cudaMemcpy3D(&cp), "volume upload");
    cudaResourceDesc res{};
    res.resType = cudaResourceTypeArray;
    res.res.array.array = array_;
    cudaTextureDesc td{};
    td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeClamp;
    td.filterMode = cudaFilterModeLinear;
    td.readMode = cudaReadModeElementType;
    td.normalizedCoords = 0;
    check(cudaCreateTextureObject(&sampler_.tex, &res, &td, nullptr), "cudaCreateTextureObject");
    skip_map_.build_minmax(full);
  }

  void set_transfer(const TransferTable& t) override {
    table_ = t;
    tf_rgb_.upload(reinterpret_cast<const float4*>(t.rgb_sigma.data()), t.rgb_sigma.size());
    tf_blur_.upload(t.blur.data(), t.blur.size());
    skip_map_.invalidate();
    alpha_ds_ = -1.f;
  }

  double render(const RenderParams& p, bool accumulate, RenderStats* stats) override {
    if (!sampler_.tex) throw std::logic_error("render() before set_volume()");
    if (!tf_rgb_.ptr) throw std::logic_error("render() before set_transfer()");
    const int W = p.camera.width, H = p.camera.height;
    const size_t n = size_t(W) * size_t(H);
    if (frame_.count != n) {
      frame_.resize(n);
      sum_.resize(n);
      accumulate = false;
    }
    TransferTableView tf = table_.view();
    tf.rgb_sigma = reinterpret_cast<const Vec4*>(tf_rgb_.ptr);
    tf.blur = tf_blur_.ptr;
    if (alpha_ds_ != p.step_mm) {
      std::vector<float> a(table_.rgb_sigma.size());
      nominal_step_alphas(table_, p.step_mm, a.data());
      tf_alpha_.upload(a.data(), a.size());
      alpha_ds_ = p.step_mm;
    }
    tf.alpha_nominal = tf_alpha_.ptr;
    tf.nominal_ds = p.step_mm;
    SamplingTables tabs{S_.ptr, P_.ptr};
    const KernelVariant variant = select_variant(p);
    SkipGridView skip;
    // A downsampled texture's trilinear footprint spans more than a full-resolution brick's apron: no skipping then.
    if (p.empty_space_skipping && downsampled_ == 1) {
      const float reach = variant.sampling != KernelSampling::None ? p.blur_reach_index : 0.f;
      if (skip_map_.update(table_)) occupancy_.upload(skip_map_.distances().data(), skip_map_.distances().size());
      skip = skip_map_.view(reach);
      skip.distance = occupancy_.ptr;
    }
    dim3 block(16, 8), grid((W + 15) / 16, (H + 7) / 8);
    check(cudaEventRecord(start_), "cudaEventRecord");
    dispatch_variant(variant, [&](auto k, auto dof, auto tfbb, auto shade) {
      raycast_kernel<decltype(k)::value, decltype(dof)::value, decltype(tfbb)::value, decltype(shade)::value>
          <<<grid, block>>>(p, sampler_, tf, tabs, skip, frame_.ptr, sum_.ptr, accumulate ? 1 : 0);
    });
    check(cudaGetLastError(), "raycast kernel launch");
    check(cudaEventRecord(stop_), "cudaEventRecord");
    check(cudaEventSynchronize(stop_), "raycast kernel");
    float ms = 0.f;
    check(cudaEventElapsedTime(&ms, start_, stop_), "cudaEventElapsedTime");
    frames_ = accumulate ? frames_ + 1 : 1;
    width_ = W;
    height_ = H;
    if (stats) *stats = RenderStats{uint64_t(n), 0, 0, 0};  // per-step counters are a CPU-backend feature
    return double(ms);
  }

  double render_fetch_only(const RenderParams& p, uint64_t* steps_out) override {
    const int W = p.camera.width, H = p.camera.height;
    DeviceBuffer<float> sink;
    sink.resize(size_t(W) * size_t(H));
    DeviceBuffer<unsigned long long> steps;
    steps.resize(1);
    check(cudaMemset(steps.ptr, 0, sizeof(unsigned long long)), "cudaMemset");
    dim3 block(16, 8), grid((W + 15) / 16, (H + 7) / 8);
    check(cudaEventRecord(start_), "cudaEventRecord");
    fetch_only_kernel<<<grid, block>>>(p, sampler_, sink.ptr, steps.ptr);
    check(cudaGetLastError(), "fetch-only kernel launch");
    check(cudaEventRecord(stop_), "cudaEventRecord");
    check(cudaEventSynchronize(stop_), "fetch-only kernel");
    float ms = 0.f;
    check(cudaEventElapsedTime(&ms, start_, stop_), "cudaEventElapsedTime");
    unsigned long long host_steps = 0;
    check(cudaMemcpy(&host_steps, steps.ptr, sizeof(host_steps), cudaMemcpyDeviceToHost), "steps readback");
    if (steps_out) *steps_out = host_steps;
    return double(ms);
  }

  int frames_accumulated() const override { return frames_; }

  const void* device_frame(float* scale) override {
    if (scale) *scale = frames_ > 0 ? 1.f / float(frames_) : 0.f;
    return sum_.ptr;  // frame 0 writes sum = frame, so one buffer serves both cases
  }

  void read_image(Image& out) override {
    out.width = width_;
    out.height = height_;
    out.pixels.resize(sum_.count);
    if (frames_ <= 1) {
      check(cudaMemcpy(out.pixels.data(), frame_.ptr, sum_.count * sizeof(float4), cudaMemcpyDeviceToHost),
            "image readback");
      return;
    }
    check(cudaMemcpy(out.pixels.data(), sum_.ptr, sum_.count * sizeof(float4), cudaMemcpyDeviceToHost),
          "image readback");
    const float inv = 1.f / float(frames_);
    for (Vec4& c : out.pixels) c = {c.x * inv, c.y * inv, c.z * inv, c.w * inv};
  }

 private:
  void release_volume() {
    if (sampler_.tex) cudaDestroyTextureObject(sampler_.tex);
    if (array_) cudaFreeArray(array_);
    sampler_.tex = 0;
    array_ = nullptr;
  }

  std::string name_;
  cudaArray_t array_ = nullptr;
  CudaSampler sampler_;
  TransferTable table_;
  DeviceBuffer<float4> tf_rgb_;
  DeviceBuffer<uint8_t> tf_blur_;
  DeviceBuffer<float> tf_alpha_;
  float alpha_ds_ = -1.f;
  EmptySpaceMap skip_map_;
  DeviceBuffer<uint8_t> occupancy_;
  DeviceBuffer<uint16_t> S_;
  DeviceBuffer<uint32_t> P_;
  DeviceBuffer<float4> frame_, sum_;
  cudaEvent_t start_{}, stop_{};
  int frames_ = 0, width_ = 0, height_ = 0;
  int downsampled_ = 1;
};

}  // namespace

bool cuda_device_present(std::string* why) {
  int count = 0;
  cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0) {
    if (why) *why = e != cudaSuccess ? cudaGetErrorString(e) : "no CUDA device found";
    return false;
  }
  return true;
}

std::unique_ptr<Renderer> make_cuda_renderer() { return std::make_unique<CudaRenderer>(); }

}  // namespace fdvr
