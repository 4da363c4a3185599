#include "renderer.h"

#include <stdexcept>

#include "cuda_backend.h"

namespace fdvr {

std::unique_ptr<Renderer> make_cpu_renderer();

std::unique_ptr<Renderer> make_renderer(Backend backend, const RendererOptions& options) {
  if (backend == Backend::Cpu) return make_cpu_renderer();
#if FOCUSDVR_HAVE_CUDA
  return make_cuda_renderer(options.gpu_sm_limit);
#else
  (void)options;
  throw std::runtime_error("the CUDA backend is not built into this binary (configure with -DFOCUSDVR_CUDA=ON)");
#endif
}

bool cuda_backend_available(std::string* why) {
#if FOCUSDVR_HAVE_CUDA
  return cuda_device_present(why);
#else
  if (why) *why = "built without CUDA";
  return false;
#endif
}

bool gpu_memory_in_use(size_t* used_bytes, size_t* total_bytes) {
#if FOCUSDVR_HAVE_CUDA
  std::string why;
  return cuda_device_present(&why) && cuda_memory_in_use(used_bytes, total_bytes);
#else
  (void)used_bytes;
  (void)total_bytes;
  return false;
#endif
}

Image render_progressive(Renderer& r, RenderParams p, int frames) {
  for (int k = 0; k < frames; ++k) {
    p.frame = uint32_t(k);
    r.render(p, k > 0);
  }
  Image out;
  r.read_image(out);
  return out;
}

}  // namespace fdvr
