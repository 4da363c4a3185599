// Everything one frame needs, as plain data the CPU and CUDA backends read alike.
#pragma once

#include <cstdint>

#include "common.h"
#include "fbcc.h"
#include "lens.h"

namespace fdvr {

// How blurred samples are drawn (design section 3 and its baselines).
enum class KernelSampling : int {
  None = 0,                    // no blur at all: the full-focus ray caster
  Stochastic = 1,              // permutation windows + central reflection (the thesis's method)
  Random = 2,                  // one pseudo-random kernel point per step (aliasing baseline)
  StochasticNoReflection = 3,  // permutation windows, no central reflection
  FullKernel = 4,              // all n^2 kernel points at every step (ground truth)
  StochasticCoherent = 5,      // the thesis's method with one permutation per warp-sized pixel tile (bench method)
  Prefiltered = 6,             // one fetch from a mip pyramid of the classified volume per step (bench method)
};

struct Camera {
  Vec3 position;                 // patient mm
  Vec3 right, up, forward;       // orthonormal; forward is the view axis (camera z)
  float pixel_pitch = 0.f;       // 2 tan(fov_x / 2) / width: pixel size on the plane at unit depth
  int width = 0, height = 0;
};

struct ClipPlane {
  Vec3 normal;   // patient space, unit length
  float offset;  // points p with dot(normal, p) >= offset are kept
};

constexpr int kMaxClipPlanes = 6;

struct Shading {
  float ambient = 0.35f, diffuse = 0.65f, specular = 0.25f, shininess = 24.f;
};

struct RenderParams {
  Camera camera;
  Int3 dims;
  Affine patient_to_index;       // patient mm -> voxel index (voxel centres at integers)
  Vec3 crop_lo, crop_hi;         // visible box in voxel index space, within [-0.5, dims - 0.5]
  int clip_plane_count = 0;
  ClipPlane clip_planes[kMaxClipPlanes];

  LensParams lens;
  KernelSampling sampling = KernelSampling::None;
  bool dof = false;              // blur from depth (thin lens)
  int dof_max_blur = 30;         // largest DoF blur level over the volume's depth range; DoF is inactive when 1
  bool tfbb = false;             // blur from the TF material
  int tfbb_max_blur = 1;         // largest material blur level; TFBB is inactive (plain variant) when it is 1
  // Focus-based chroma coding, its constants worked out from the mode, the strength and lens.n_max (scene_build);
  // the kernels read them from the launch's parameters, so they hold no register across the march.
  FbccCoder fbcc;
  Vec4 empty_rgba{0.5f, 0.5f, 0.5f, 0.f};  // edge highlighting colour of samples outside the volume; alpha 0
  Vec4 background{0.f, 0.f, 0.f, 1.f};
  bool shading = false;
  Shading shade;

  float step_mm = 0.5f;
  float early_termination = 0.99f;
  bool jitter = true;            // per-pixel start offset (fixed across frames), breaks wood-grain banding
  uint32_t seed = 1;
  uint32_t frame = 0;            // stochastic frames of a still view use new seeds
  int max_steps = 1 << 20;       // a hard bound per ray, far above any real volume's need

  // Extra margin (voxel index units) around the crop box that DoF rays still march through, so blurred
  // edges are not cut (design section 4); 0 when no blur is active.
  float blur_margin_index = 0.f;
  // Largest lateral reach of a kernel point (voxel index units), DoF or TFBB: empty-space skipping dilates the
  // occupancy by this much when blur is active.
  float blur_reach_index = 0.f;
  bool empty_space_skipping = true;
  // Prefiltered estimator, DoF only: the most grid steps one blurred read may stand for (a power of two; 1: one read
  // per grid step). See PrefilterStride (prefilter.h).
  int prefilter_max_stride = 16;
  // CPU backend only: render with the per-pixel reference caster even where the SIMD packet caster applies
  // (kernels/cpu_packet.h); the CUDA backend ignores it.
  bool cpu_reference_path = false;
};

struct RenderStats {
  uint64_t rays = 0;
  uint64_t steps = 0;           // ray steps taken
  uint64_t volume_fetches = 0;  // trilinear fetches of any kind
  uint64_t kernel_fetches = 0;  // fetches at kernel points (0 when no blur is active)
};

}  // namespace fdvr
