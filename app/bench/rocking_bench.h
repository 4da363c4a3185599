// focusdvr-bench --rocking K: what the kiosk's rocking mode (motion parallax at full quality) costs. For each
// scene, size and backend it renders the K poses along one rocking cycle (app/scene/rock_pose.h, the kiosk's
// own poses), each to convergence (`frames` progressive frames, the kiosk's render.refine_frames), and
// converts each converged pose to the RGBA8 frame the kiosk keeps. It reports the time per converged pose,
// the time to fill the cache, and the memory: K * width * height * 4 bytes of host memory (the kiosk keeps the
// frames there; the GPU holds only its usual accumulation buffer, width * height * 16 bytes (float4), and the
// presenter's texture). On CUDA the device memory in use is also measured before and after. Written to
// OUT/rocking.json.
#pragma once

#include <string>
#include <vector>

#include "bench_runner.h"

namespace fdvr {

struct RockingBenchRecord {
  std::string scene, backend, device, size;
  int poses = 0, frames_per_pose = 0;
  std::vector<double> pose_ms;        // converged pose: the sum over its frames (backend timing)
  double fill_ms = 0.0;               // all poses, wall clock, conversion to RGBA8 included
  double convert_ms = 0.0;            // float4 -> RGBA8 of one pose on the host (median)
  double cache_bytes = 0.0;           // K * width * height * 4 (host)
  double gpu_frame_bytes = 0.0;       // the renderer's accumulation buffer (float4), on the device for CUDA
  double pose_rms_step = 0.0;         // RMS difference of neighbouring poses (8-bit), so the poses really move
  // Measured on CUDA (cudaMemGetInfo, the whole device): before the renderer exists (the CUDA context only),
  // and after the cache is filled (volume, brick maps, tables, accumulation buffer); -1 on the CPU.
  double gpu_used_before_bytes = -1.0, gpu_used_after_bytes = -1.0, gpu_total_bytes = -1.0;
};

std::vector<RockingBenchRecord> run_rocking_bench(const BenchOptions& o, int poses, int frames_per_pose,
                                                  double amplitude_deg);
// Writes OUT/rocking.json (appends nothing: the whole list) and returns its path.
std::string write_rocking_report(const std::vector<RockingBenchRecord>& records, const std::string& out_dir,
                                 const std::string& command_line);

}  // namespace fdvr
