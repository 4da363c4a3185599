// What the bench measures: one record per cell of the matrix (scene x method x image size x backend), plus
// the ratios the thesis reports and the variant-overhead measurement. The JSON schema is in README.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "texture_ceiling.h"

namespace fdvr {

// A method of the matrix: a DoF sampling mode and how many progressive frames are averaged.
struct BenchMethod {
  std::string name;      // full-focus | stochastic | random | stochastic-no-reflection | full-kernel |
                         // progressive-stochastic | full-pipeline | fetch-only
  std::string dof_mode;  // the scene's effects.dof value
  int frames = 1;
  bool full_pipeline = false;  // also TFBB (the scene's blur levels) and FBCC gradient red-blue: no error measured
};

struct ImageSize {
  int width = 0, height = 0;
};

struct CellRecord {
  std::string scene, scene_file, volume_source, volume_units;
  int dims[3] = {0, 0, 0};
  std::string backend, device, method, variant;
  int frames = 1;
  ImageSize image;     // the image the scene describes
  ImageSize rendered;  // the rays actually cast: the image, or its central window
  bool window = false;
  float step_mm = 0.f;
  int samples_per_ray = 0;
  float aperture_mm = 0.f, focus_mm = 0.f;
  int n_max = 0, n_near = 1, n_far = 1;  // blur level at the volume's nearest and farthest corner depth
  int warmup = 0, repeats = 0;
  std::vector<double> ms;  // per repeat (for progressive: the sum over its frames)
  double ms_median = 0, ms_min = 0;
  uint64_t steps = 0;      // ray steps of one frame
  std::string steps_source;  // render-stats | cpu-render-stats | fetch-only
  uint64_t volume_fetches = 0, kernel_fetches = 0;  // counted by the method itself (CPU, or the GPU's counting twin)
  double samples_per_s = 0, fraction_of_ceiling = 0;
  bool has_error = false;
  double psnr_db = 0, ssim = 0, rmse = 0;
  std::string note;
};

struct RatioRecord {
  std::string scene, backend;
  ImageSize image, rendered;
  double full_focus_ms = 0, stochastic_ms = 0, full_kernel_ms = 0, full_pipeline_ms = 0;
  double dof_share_of_full_focus = 0;     // full-focus ms / stochastic ms (= DoF fps / full-focus fps)
  double stochastic_over_full_kernel = 0; // full-kernel ms / stochastic ms
  double full_pipeline_share_of_dof = 0;  // stochastic ms / full-pipeline ms (thesis: 60-75%)
  double full_kernel_fetches_per_step = 0;  // counted texture fetches / steps of the full kernel (skipping lowers it)
  // Kernel points / steps of the full kernel: the mean n^2 of its work, counted before any point is skipped
  // (n = 1 steps count 0, their centre fetch is in the fetches above).
  double full_kernel_points_per_step = 0;
};

struct OverheadRecord {
  std::string scene, backend, plain_variant, full_variant, dispatch_variant;
  ImageSize image, rendered;
  double plain_ms = 0, full_ms = 0, dispatch_ms = 0;
  double overhead_percent = 0;           // full pipeline, every feature on but inactive, over plain
  double dispatch_overhead_percent = 0;  // DoF on with aperture 0: the dispatcher must pick plain
  double max_abs_diff = 0, dispatch_max_abs_diff = 0;
};

struct MachineInfo {
  std::string date, cpu_model, compiler;
  std::string load_before, load_after;  // /proc/loadavg: other work on the machine skews the times
  int threads = 0, hardware_threads = 0;
  std::vector<std::string> devices;
};

struct BenchReport {
  MachineInfo machine;
  std::string command_line;
  std::vector<std::string> notes;
  std::vector<CellRecord> cells;
  std::vector<RatioRecord> ratios;
  std::vector<OverheadRecord> overheads;
  std::vector<TextureCeilingRecord> texture_ceiling;  // the GPU texture microbench, same process
};

}  // namespace fdvr
