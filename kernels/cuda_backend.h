// Entry points of the CUDA backend (render_cuda.cu); only declared when it is built.
#pragma once

#include <memory>
#include <string>

namespace fdvr {
class Renderer;
#if FOCUSDVR_HAVE_CUDA
std::unique_ptr<Renderer> make_cuda_renderer();
bool cuda_device_present(std::string* why);
#endif
}  // namespace fdvr
