// A CUDA green context: the renderer confined to a subset of the GPU's SMs (CUDA driver API SM resource split).
// The embedded proxy: 16 SMs of a desktop GPU stand for an Orin-class SM count. It changes no device setting:
// the split exists only inside this process, and other work keeps the whole GPU.
#pragma once

#include <cuda_runtime.h>

#include <memory>
#include <string>

namespace fdvr {

class GreenContext {
 public:
  // Throws std::runtime_error naming the problem (driver too old, no SM split of that size, ...).
  static std::unique_ptr<GreenContext> create(int sm_count);
  ~GreenContext();
  GreenContext(const GreenContext&) = delete;
  GreenContext& operator=(const GreenContext&) = delete;

  cudaStream_t stream() const { return stream_; }  // a stream of the green context (cuGreenCtxStreamCreate)
  int sm_count() const { return sms_; }             // SMs the split really gave (rounded to the granularity)
  int device_sm_count() const { return device_sms_; }
  void push() const;  // make the green context current on this thread (runtime calls then use it)
  void pop() const;

 private:
  GreenContext() = default;
  void* green_ = nullptr;  // CUgreenCtx
  void* ctx_ = nullptr;    // CUcontext of the green context
  cudaStream_t stream_ = nullptr;
  int sms_ = 0, device_sms_ = 0;
};

// Current for the scope when g is set; nothing otherwise.
class GreenScope {
 public:
  explicit GreenScope(const GreenContext* g) : g_(g) {
    if (g_) g_->push();
  }
  ~GreenScope() {
    if (g_) g_->pop();
  }
  GreenScope(const GreenScope&) = delete;
  GreenScope& operator=(const GreenScope&) = delete;

 private:
  const GreenContext* g_;
};

}  // namespace fdvr
