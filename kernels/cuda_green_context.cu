#include "cuda_green_context.h"

#include <cuda.h>

#include <stdexcept>

namespace fdvr {

namespace {

// Driver entry points through the runtime, so nothing links libcuda directly: binaries still start (and the CPU
// backend still runs) on machines without the NVIDIA driver.
template <class F>
F driver_fn(const char* name) {
  void* fn = nullptr;
  cudaDriverEntryPointQueryResult q{};
  cudaError_t e = cudaGetDriverEntryPointByVersion(name, &fn, CUDART_VERSION, cudaEnableDefault, &q);
  if (e != cudaSuccess || q != cudaDriverEntryPointSuccess || !fn)
    throw std::runtime_error(std::string("green context: the driver has no ") + name + " (CUDA driver too old?)");
  return reinterpret_cast<F>(fn);
}

void cu_check(CUresult r, const char* what) {
  if (r == CUDA_SUCCESS) return;
  const char* msg = nullptr;
  static auto err = driver_fn<CUresult (*)(CUresult, const char**)>("cuGetErrorString");
  err(r, &msg);
  throw std::runtime_error(std::string("green context: ") + what + ": " + (msg ? msg : "unknown error"));
}

}  // namespace

std::unique_ptr<GreenContext> GreenContext::create(int sm_count) {
  if (sm_count < 1) throw std::runtime_error("green context: the SM count must be at least 1");
  // The primary context first (the driver advises it before green contexts are made).
  if (cudaFree(nullptr) != cudaSuccess) throw std::runtime_error("green context: no CUDA device");
  auto device_get = driver_fn<CUresult (*)(CUdevice*, int)>("cuDeviceGet");
  auto get_resource = driver_fn<CUresult (*)(CUdevice, CUdevResource*, CUdevResourceType)>("cuDeviceGetDevResource");
  auto split = driver_fn<CUresult (*)(CUdevResource*, unsigned*, const CUdevResource*, CUdevResource*, unsigned, unsigned)>(
      "cuDevSmResourceSplitByCount");
  auto gen_desc = driver_fn<CUresult (*)(CUdevResourceDesc*, CUdevResource*, unsigned)>("cuDevResourceGenerateDesc");
  auto green_create = driver_fn<CUresult (*)(CUgreenCtx*, CUdevResourceDesc, CUdevice, unsigned)>("cuGreenCtxCreate");
  auto from_green = driver_fn<CUresult (*)(CUcontext*, CUgreenCtx)>("cuCtxFromGreenCtx");
  auto stream_create = driver_fn<CUresult (*)(CUstream*, CUgreenCtx, unsigned, int)>("cuGreenCtxStreamCreate");

  int dev_index = 0;
  cudaGetDevice(&dev_index);
  CUdevice dev{};
  cu_check(device_get(&dev, dev_index), "cuDeviceGet");
  CUdevResource all{};
  cu_check(get_resource(dev, &all, CU_DEV_RESOURCE_TYPE_SM), "cuDeviceGetDevResource");
  if (unsigned(sm_count) > all.sm.smCount)
    throw std::runtime_error("green context: " + std::to_string(sm_count) + " SMs asked, the GPU has " +
                             std::to_string(all.sm.smCount));
  CUdevResource part{}, rest{};
  unsigned groups = 1;
  cu_check(split(&part, &groups, &all, &rest, 0, unsigned(sm_count)), "cuDevSmResourceSplitByCount");
  if (groups < 1) throw std::runtime_error("green context: no group of " + std::to_string(sm_count) + " SMs");
  CUdevResourceDesc desc{};
  cu_check(gen_desc(&desc, &part, 1), "cuDevResourceGenerateDesc");
  std::unique_ptr<GreenContext> g(new GreenContext);
  CUgreenCtx green{};
  cu_check(green_create(&green, desc, dev, CU_GREEN_CTX_DEFAULT_STREAM), "cuGreenCtxCreate");
  g->green_ = green;
  CUcontext ctx{};
  cu_check(from_green(&ctx, green), "cuCtxFromGreenCtx");
  g->ctx_ = ctx;
  CUstream s{};
  cu_check(stream_create(&s, green, CU_STREAM_NON_BLOCKING, 0), "cuGreenCtxStreamCreate");
  g->stream_ = reinterpret_cast<cudaStream_t>(s);
  g->sms_ = int(part.sm.smCount);
  g->device_sms_ = int(all.sm.smCount);
  return g;
}

GreenContext::~GreenContext() {
  try {
    if (stream_) {
      push();
      cudaStreamDestroy(stream_);
      pop();
    }
    if (green_) driver_fn<CUresult (*)(CUgreenCtx)>("cuGreenCtxDestroy")(static_cast<CUgreenCtx>(green_));
  } catch (...) {
  }
}

void GreenContext::push() const {
  static auto push_fn = driver_fn<CUresult (*)(CUcontext)>("cuCtxPushCurrent");
  cu_check(push_fn(static_cast<CUcontext>(ctx_)), "cuCtxPushCurrent");
}

void GreenContext::pop() const {
  static auto pop_fn = driver_fn<CUresult (*)(CUcontext*)>("cuCtxPopCurrent");
  CUcontext old{};
  pop_fn(&old);
}

}  // namespace fdvr
