// The renderer interface both backends implement, and the dispatcher that picks the smallest kernel
// variant for a frame's feature set.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "image.h"
#include "render_params.h"
#include "transfer_function.h"
#include "volume.h"

namespace fdvr {

enum class Backend { Cpu, Cuda };

// Which compiled variant renders a frame: the features that are really in use (e.g. Phi = 0 turns DoF off).
struct KernelVariant {
  KernelSampling sampling = KernelSampling::None;
  bool dof = false, tfbb = false, shading = false;
  std::string name() const;
};
KernelVariant select_variant(const RenderParams& p);
// How far (voxel index units) the variant's blur reads beyond what the TF makes visible: the margin empty-space
// skipping dilates the visible box by. The prefiltered estimator's one fetch reads further than the kernel's points
// (prefilter.h): at most 16/3 footprints + 1/2 voxel, and a footprint is at most 0.58 n pixels where the kernel
// reaches 0.71 n + 1 (scene_build.cpp), so 5 times the kernel's reach plus 8 voxels (the footprint is at least one
// voxel) bounds it.
float skip_reach_index(const KernelVariant& v, const RenderParams& p);

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual Backend backend() const = 0;
  virtual std::string device_name() const = 0;
  // The volume must outlive its use by the renderer (the CPU backend reads it in place).
  virtual void set_volume(const Volume& volume) = 0;
  virtual void set_transfer(const TransferTable& table) = 0;

  // Renders frame `p.frame` of the view. With accumulate=false the result replaces the image; with true it is
  // averaged with the frames rendered since the last non-accumulating call (progressive refinement).
  // Returns the time the frame took on the backend in milliseconds (CUDA events on the GPU).
  virtual double render(const RenderParams& p, bool accumulate, RenderStats* stats = nullptr) = 0;
  // The machine's ceiling: the same rays, nothing but trilinear fetches; returns ms and the step count.
  virtual double render_fetch_only(const RenderParams& p, uint64_t* steps) = 0;
  virtual int frames_accumulated() const = 0;
  virtual void read_image(Image& out) = 0;
  // Zero-copy presentation: the device address of the accumulated image (width * height float4, RGBA, top row
  // first; multiply by *scale = 1 / frames to get the mean), valid until the next render call. nullptr on the
  // CPU backend, which presents through read_image.
  virtual const void* device_frame(float* scale) {
    (void)scale;
    return nullptr;
  }
};

struct RendererOptions {
  // CUDA: run on this many SMs only, through a CUDA green context (the embedded-target proxy); 0 = the whole GPU.
  int gpu_sm_limit = 0;
};

// Throws std::runtime_error naming the problem when the backend is not built or no device is present.
std::unique_ptr<Renderer> make_renderer(Backend backend, const RendererOptions& options = {});
bool cuda_backend_available(std::string* why = nullptr);
// The GPU's memory in use by every context on it (total - free) and its total; false without CUDA or a device.
// Measured, so a report can state what a feature really costs on the device.
bool gpu_memory_in_use(size_t* used_bytes, size_t* total_bytes);

// Renders frames 0..frames-1 and returns their mean (frame k of a still view = the mean of its first k).
Image render_progressive(Renderer& r, RenderParams p, int frames);

}  // namespace fdvr
