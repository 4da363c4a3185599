// Entry points of the CUDA backend (render_cuda.cu); only declared when it is built.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace fdvr {
class Renderer;
#if FOCUSDVR_HAVE_CUDA
// sm_limit > 0: run on that many SMs only (a CUDA green context; see cuda_green_context.h).
std::unique_ptr<Renderer> make_cuda_renderer(int sm_limit = 0);
bool cuda_device_present(std::string* why);
// Device 0's memory in use (total - free, every context on it) and its total, in bytes.
bool cuda_memory_in_use(size_t* used_bytes, size_t* total_bytes);
#endif
}  // namespace fdvr
