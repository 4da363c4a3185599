// The CUDA backend: the shared ray caster with the volume in a 3D texture (hardware trilinear filtering,
// clamp addressing), one thread per pixel, frames timed with CUDA events, accumulation on the device.
#include <cuda_fp16.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <numeric>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "cuda_backend.h"
#include "cuda_green_context.h"
#include "cuda_raycast.cuh"
#include "prefilter_build.h"
#include "raycast.h"
#include "renderer.h"
#include "sampling_tables.h"

namespace fdvr {

namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

// The renderer's own ceiling: the full-focus rays and steps with nothing but trilinear fetches. Four independent
// fetches in flight per thread (separate sums) and a per-pixel step count instead of a shared atomic, so the
// ceiling is bounded by the texture unit, not by one dependent chain or one contended address.
__global__ void fetch_only_kernel(RenderParams p, CudaSampler vol, float* sink, uint32_t* steps) {
  int x = blockIdx.x * blockDim.x + threadIdx.x, y = blockIdx.y * blockDim.y + threadIdx.y;
  if (x >= p.camera.width || y >= p.camera.height) return;
  Ray ray = setup_ray(p, x, y, false);
  float s0 = 0.f, s1 = 0.f, s2 = 0.f, s3 = 0.f;
  int s = 0;
  if (ray.t1 > ray.t0) {
    // The steps of cast_ray_fetch_only (raycast.h): t = (kf + s) * step while t <= t1.
    const float kf = ceilf(ray.t0 / p.step_mm), st = p.step_mm;
    for (; s + 3 < p.max_steps; s += 4) {
      const float t3 = (kf + float(s + 3)) * st;
      if (t3 > ray.t1) break;
      s0 += vol.sample(ray.origin_i + ray.dir_i * ((kf + float(s)) * st));
      s1 += vol.sample(ray.origin_i + ray.dir_i * ((kf + float(s + 1)) * st));
      s2 += vol.sample(ray.origin_i + ray.dir_i * ((kf + float(s + 2)) * st));
      s3 += vol.sample(ray.origin_i + ray.dir_i * t3);
    }
    for (; s < p.max_steps; ++s) {
      const float t = (kf + float(s)) * st;
      if (t > ray.t1) break;
      s0 += vol.sample(ray.origin_i + ray.dir_i * t);
    }
  }
  const size_t i = size_t(y) * size_t(p.camera.width) + size_t(x);
  sink[i] = (s0 + s1) + (s2 + s3);
  steps[i] = uint32_t(s);
}

// Copies a tightly packed host volume of d texels of `texel_bytes` each into a 3D CUDA array (or one mip level).
void upload_3d(cudaArray_t dst, const void* src, size_t texel_bytes, Int3 d, const char* what) {
  cudaMemcpy3DParms cp{};
  cp.srcPtr = make_cudaPitchedPtr(const_cast<void*>(src), size_t(d.x) * texel_bytes, size_t(d.x), size_t(d.y));
  cp.dstArray = dst;
  cp.extent = make_cudaExtent(size_t(d.x), size_t(d.y), size_t(d.z));
  cp.kind = cudaMemcpyHostToDevice;
  check(cudaMemcpy3D(&cp), what);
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
  explicit CudaRenderer(int sm_limit) {
    std::string why;
    if (!cuda_device_present(&why)) throw std::runtime_error("no CUDA device: " + why);
    cudaDeviceProp prop{};
    check(cudaGetDeviceProperties(&prop, 0), "cudaGetDeviceProperties");
    name_ = prop.name;
    if (sm_limit > 0) {
      green_ = GreenContext::create(sm_limit);
      stream_ = green_->stream();
      name_ += " (green context: " + std::to_string(green_->sm_count()) + " of " +
               std::to_string(green_->device_sm_count()) + " SMs)";
    }
    GreenScope scope(green_.get());
    HostSamplingTables t = build_sampling_tables(kMaxKernel);
    S_.upload(t.S.data(), t.S.size());
    P_.upload(t.P.data(), t.P.size());
    check(cudaEventCreate(&start_), "cudaEventCreate");
    check(cudaEventCreate(&stop_), "cudaEventCreate");
  }
  ~CudaRenderer() override {
    GreenScope scope(green_.get());
    release_volume();
    cudaEventDestroy(start_);
    cudaEventDestroy(stop_);
    S_.resize(0);
    P_.resize(0);
    tf_rgb_.resize(0);
    tf_blur_.resize(0);
    tf_rgba_nominal_.resize(0);
    occupancy_.resize(0);
    frame_.resize(0);
    sum_.resize(0);
    counters_.resize(0);
    fetch_sink_.resize(0);
    fetch_steps_.resize(0);
  }
  Backend backend() const override { return Backend::Cuda; }
  std::string device_name() const override { return name_; }

  void set_volume(const Volume& full) override {
    GreenScope scope(green_.get());
    release_volume();
    volume_ = &full;
    // A volume larger than the GPU's free memory is rendered downsampled (box-averaged 2x, 4x, ...) with a
    // notice, never a failed allocation. FOCUSDVR_GPU_MEMORY_LIMIT_MB caps the memory considered (for tests).
    size_t free_bytes = 0, total_bytes = 0;
    check(cudaMemGetInfo(&free_bytes, &total_bytes), "cudaMemGetInfo");
    if (const char* limit = std::getenv("FOCUSDVR_GPU_MEMORY_LIMIT_MB"))
      free_bytes = std::min(free_bytes, size_t(std::strtoull(limit, nullptr, 10)) << 20);
    const size_t budget = free_bytes / 10 * 8;  // headroom for frame buffers and tables
    int factor = 1;
    while (factor < 64 && full.voxel_count() / (size_t(factor) * factor * factor) * sizeof(uint16_t) > budget) factor *= 2;
    Volume reduced;
    if (factor > 1) {
      reduced = downsample(full, factor);
      std::fprintf(stderr, "focusdvr: notice: %s (%dx%dx%d, %.0f MiB) does not fit the GPU's %.0f MiB free; "
                   "rendering it downsampled %dx (%dx%dx%d)\n", full.source.c_str(), full.dims.x, full.dims.y,
                   full.dims.z, double(full.voxel_count() * sizeof(uint16_t)) / 1048576.0, double(free_bytes) / 1048576.0,
                   factor, reduced.dims.x, reduced.dims.y, reduced.dims.z);
    }
    const Volume& v = factor > 1 ? reduced : full;
    sampler_.scale = 1.f / float(factor);
    downsampled_ = factor;
    // 16-bit voxels over the volume's value range: the quantum is range / 65535 (0.06 HU for a 4096 HU range),
    // far below the texture unit's own 8-bit interpolation weights.
    float lo = 0.f, hi = 1.f;
    value_range(v, lo, hi);
    if (!(hi > lo)) hi = lo + 1.f;
    sampler_.v0 = lo;
    sampler_.range = hi - lo;
    std::vector<uint16_t> q;
    quantize_u16(v, lo, hi, q);
    cudaChannelFormatDesc desc = cudaCreateChannelDesc<uint16_t>();
    cudaExtent ext = make_cudaExtent(size_t(v.dims.x), size_t(v.dims.y), size_t(v.dims.z));
    check(cudaMalloc3DArray(&array_, &desc, ext), "cudaMalloc3DArray (volume larger than GPU memory?)");
    upload_3d(array_, q.data(), sizeof(uint16_t), v.dims, "volume upload");
    cudaResourceDesc res{};
    res.resType = cudaResourceTypeArray;
    res.res.array.array = array_;
    cudaTextureDesc td{};
    td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeClamp;
    td.filterMode = cudaFilterModeLinear;
    td.readMode = cudaReadModeNormalizedFloat;
    td.normalizedCoords = 0;
    check(cudaCreateTextureObject(&sampler_.tex, &res, &td, nullptr), "cudaCreateTextureObject");
    // A quantized voxel lies within half a quantum of its float value and the texture interpolates convexly, so one
    // quantum of slack keeps every brick that a texture sample could see as visible.
    skip_map_.build_minmax(full, (hi - lo) / 65535.f);
  }

  void set_transfer(const TransferTable& t) override {
    GreenScope scope(green_.get());
    table_ = t;
    prefilter_stamp_.invalidate();
    tf_rgb_.upload(reinterpret_cast<const float4*>(t.rgb_sigma.data()), t.rgb_sigma.size());
    tf_blur_.upload(t.blur.data(), t.blur.size());
    skip_map_.invalidate();
    alpha_ds_ = -1.f;
  }

  double render(const RenderParams& p, bool accumulate, RenderStats* stats) override {
    GreenScope scope(green_.get());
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
      rgba_nominal_host_.resize(table_.rgb_sigma.size());
      nominal_step_rgba(table_, p.step_mm, rgba_nominal_host_.data());
      tf_rgba_nominal_.upload(reinterpret_cast<const float4*>(rgba_nominal_host_.data()), rgba_nominal_host_.size());
      alpha_ds_ = p.step_mm;
    }
    tf.rgba_nominal = reinterpret_cast<const Vec4*>(tf_rgba_nominal_.ptr);
    tf.nominal_ds = p.step_mm;
    const KernelVariant variant = select_variant(p);
    if (variant.sampling == KernelSampling::Prefiltered && !prefilter_stamp_.current(p)) {
      TransferTableView host_tf = table_.view();
      host_tf.rgba_nominal = rgba_nominal_host_.data();
      host_tf.nominal_ds = p.step_mm;
      PrefilterPyramid pyramid;  // host memory only until it is uploaded
      build_prefilter_pyramid(*volume_, host_tf, p, pyramid);
      upload_prefilter(pyramid);
      prefilter_stamp_.set(p);
    }
    RaycastLaunch a;
    a.p = p;
    a.vol = sampler_;
    a.tf = tf;
    a.tabs = SamplingTables{S_.ptr, P_.ptr};
    // A downsampled texture's trilinear footprint spans more than a full-resolution brick's apron: no skipping then.
    if (p.empty_space_skipping && downsampled_ == 1) {
      const float reach = skip_reach_index(variant, p);
      if (skip_map_.update(table_)) occupancy_.upload(skip_map_.distances().data(), skip_map_.distances().size());
      a.skip = skip_map_.view(reach);
      a.skip.distance = occupancy_.ptr;
    }
    const int largest_n = std::min(kMaxKernel, std::max({p.lens.n_max, p.tfbb_max_blur, 1}));
    a.perm_entries = largest_n * largest_n;
    a.frame = frame_.ptr;
    a.sum = sum_.ptr;
    a.accumulate = accumulate ? 1 : 0;
    a.block = raycast_block(W, H);
    a.grid = raycast_grid(a.block, W, H);
    a.stream = stream_;
    if (stats) {
      // The counting twin of this frame's variant, untimed and writing no image: the steps and fetches this very
      // kernel takes, so samples/s on the GPU is never borrowed from another method or backend.
      counters_.resize(3);
      check(cudaMemsetAsync(counters_.ptr, 0, 3 * sizeof(unsigned long long), stream_), "cudaMemset");
      RaycastLaunch c = a;
      c.counters = counters_.ptr;
      launch_raycast_counting(variant, c);
      check(cudaGetLastError(), "counting kernel launch");
      unsigned long long h[3] = {0, 0, 0};
      check(cudaMemcpyAsync(h, counters_.ptr, sizeof h, cudaMemcpyDeviceToHost, stream_), "counter readback");
      check(cudaStreamSynchronize(stream_), "counting kernel");
      *stats = RenderStats{uint64_t(n), h[0], h[1], h[2]};
    }
    check(cudaEventRecord(start_, stream_), "cudaEventRecord");
    launch_raycast(variant, a);
    check(cudaGetLastError(), "raycast kernel launch");
    check(cudaEventRecord(stop_, stream_), "cudaEventRecord");
    check(cudaEventSynchronize(stop_), "raycast kernel");
    float ms = 0.f;
    check(cudaEventElapsedTime(&ms, start_, stop_), "cudaEventElapsedTime");
    frames_ = accumulate ? frames_ + 1 : 1;
    width_ = W;
    height_ = H;
    return double(ms);
  }

  double render_fetch_only(const RenderParams& p, uint64_t* steps_out) override {
    GreenScope scope(green_.get());
    const int W = p.camera.width, H = p.camera.height;
    const size_t n = size_t(W) * size_t(H);
    fetch_sink_.resize(n);
    fetch_steps_.resize(n);
    const dim3 block = raycast_block(W, H), grid = raycast_grid(block, W, H);  // the renderer's own rays and warps
    check(cudaEventRecord(start_, stream_), "cudaEventRecord");
    fetch_only_kernel<<<grid, block, 0, stream_>>>(p, sampler_, fetch_sink_.ptr, fetch_steps_.ptr);
    check(cudaGetLastError(), "fetch-only kernel launch");
    check(cudaEventRecord(stop_, stream_), "cudaEventRecord");
    check(cudaEventSynchronize(stop_), "fetch-only kernel");
    float ms = 0.f;
    check(cudaEventElapsedTime(&ms, start_, stop_), "cudaEventElapsedTime");
    if (steps_out) {
      std::vector<uint32_t> h(n);
      check(cudaMemcpy(h.data(), fetch_steps_.ptr, n * sizeof(uint32_t), cudaMemcpyDeviceToHost), "steps readback");
      *steps_out = std::accumulate(h.begin(), h.end(), uint64_t(0));
    }
    return double(ms);
  }

  int frames_accumulated() const override { return frames_; }

  const void* device_frame(float* scale) override {
    if (scale) *scale = frames_ > 0 ? 1.f / float(frames_) : 0.f;
    return sum_.ptr;  // frame 0 writes sum = frame, so one buffer serves both cases
  }

  void read_image(Image& out) override {
    GreenScope scope(green_.get());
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
    release_prefilter();
  }

  void release_prefilter() {
    if (sampler_.prefilter) cudaDestroyTextureObject(sampler_.prefilter);
    if (prefilter_array_) cudaFreeMipmappedArray(prefilter_array_);
    sampler_.prefilter = 0;
    sampler_.levels = 0;
    prefilter_array_ = nullptr;
    prefilter_stamp_.invalidate();
  }

  // The classified pyramid as a mipmapped half-float RGBA texture (CudaSampler::sample_prefiltered): its levels'
  // dims halve, rounded down, exactly as the pyramid's do (prefilter.h), and it reads zero outside the box.
  void upload_prefilter(const PrefilterPyramid& pyramid) {
    release_prefilter();
    const int levels = int(pyramid.levels.size());
    if (levels == 0) return;
    const cudaChannelFormatDesc desc = cudaCreateChannelDescHalf4();
    const Int3 d0 = pyramid.dims[0];
    check(cudaMallocMipmappedArray(&prefilter_array_, &desc,
                                   make_cudaExtent(size_t(d0.x), size_t(d0.y), size_t(d0.z)), unsigned(levels)),
          "cudaMallocMipmappedArray (prefilter pyramid larger than GPU memory?)");
    std::vector<__half> texels;
    for (int m = 0; m < levels; ++m) {
      const Int3 d = pyramid.dims[size_t(m)];
      const std::vector<Vec4>& src = pyramid.levels[size_t(m)];
      texels.resize(src.size() * 4);
      for (size_t i = 0; i < src.size(); ++i) {
        texels[4 * i + 0] = __float2half(src[i].x);
        texels[4 * i + 1] = __float2half(src[i].y);
        texels[4 * i + 2] = __float2half(src[i].z);
        texels[4 * i + 3] = __float2half(src[i].w);
      }
      cudaArray_t level = nullptr;
      check(cudaGetMipmappedArrayLevel(&level, prefilter_array_, unsigned(m)), "cudaGetMipmappedArrayLevel");
      upload_3d(level, texels.data(), 4 * sizeof(__half), d, "prefilter level upload");
    }
    cudaResourceDesc res{};
    res.resType = cudaResourceTypeMipmappedArray;
    res.res.mipmap.mipmap = prefilter_array_;
    cudaTextureDesc td{};
    td.addressMode[0] = td.addressMode[1] = td.addressMode[2] = cudaAddressModeBorder;  // border colour 0: empty
    td.filterMode = cudaFilterModeLinear;
    td.mipmapFilterMode = cudaFilterModeLinear;
    td.readMode = cudaReadModeElementType;
    td.normalizedCoords = 1;
    td.minMipmapLevelClamp = 0.f;
    td.maxMipmapLevelClamp = float(levels - 1);
    check(cudaCreateTextureObject(&sampler_.prefilter, &res, &td, nullptr), "cudaCreateTextureObject (prefilter)");
    sampler_.levels = levels;
    sampler_.support = pyramid.support;
    sampler_.inv_volume_dims = {1.f / float(pyramid.volume_dims.x), 1.f / float(pyramid.volume_dims.y),
                                1.f / float(pyramid.volume_dims.z)};
  }

  std::string name_;
  const Volume* volume_ = nullptr;  // the host volume, which must outlive its use (the prefilter pyramid's source)
  cudaArray_t array_ = nullptr;
  cudaMipmappedArray_t prefilter_array_ = nullptr;
  PrefilterStamp prefilter_stamp_;  // what the uploaded pyramid was built for
  std::vector<Vec4> rgba_nominal_host_;
  CudaSampler sampler_;
  TransferTable table_;
  DeviceBuffer<float4> tf_rgb_;
  DeviceBuffer<uint8_t> tf_blur_;
  DeviceBuffer<float4> tf_rgba_nominal_;
  float alpha_ds_ = -1.f;
  EmptySpaceMap skip_map_;
  DeviceBuffer<uint8_t> occupancy_;
  DeviceBuffer<uint16_t> S_;
  DeviceBuffer<uint32_t> P_;
  DeviceBuffer<float4> frame_, sum_;
  DeviceBuffer<unsigned long long> counters_;
  DeviceBuffer<float> fetch_sink_;
  DeviceBuffer<uint32_t> fetch_steps_;
  cudaEvent_t start_{}, stop_{};
  std::unique_ptr<GreenContext> green_;  // set when the renderer runs on a subset of the SMs
  cudaStream_t stream_ = nullptr;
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

bool cuda_memory_in_use(size_t* used_bytes, size_t* total_bytes) {
  size_t free_bytes = 0, total = 0;
  if (cudaMemGetInfo(&free_bytes, &total) != cudaSuccess) return false;
  *used_bytes = total - free_bytes;
  *total_bytes = total;
  return true;
}

std::unique_ptr<Renderer> make_cuda_renderer(int sm_limit) { return std::make_unique<CudaRenderer>(sm_limit); }

}  // namespace fdvr
