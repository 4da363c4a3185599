// Entry points of the CUDA backend (render_cuda.cu); only declared when it is built.
#pragma once

#include <memory>
#include <string>

namespace fdvr {
class Renderer;
#if FOCUSDVR_HAVE_CUDA
// sm_limit > 0: run on that many SMs only (a CUDA green context; see cuda_green_context.h).
std::unique_ptr<Renderer> make_cuda_renderer(int sm_limit = 0);
bool cuda_device_present(std::string* why);
#endif
}  // namespace fdvr
