// The GPU's own texture ceiling, measured in the bench's process: trilinear fetches along coherent rays (adjacent
// threads on adjacent rays, 0.5-voxel steps, four independent fetches in flight per thread, one plain store per
// thread, no atomics) through 3D textures of 8-bit, 16-bit and 32-bit float voxels. It is what the renderer's
// fetch-only path (the scene's own camera rays through the renderer's own 16-bit texture) is compared with.
#pragma once

#include <string>
#include <vector>

namespace fdvr {

struct TextureCeilingRecord {
  std::string format;     // u8 | u16 | f32 (normalized-float reads for the integer formats, linear filtering)
  int size = 0;           // volume of size^3 voxels
  int rays_w = 0, rays_h = 0, steps = 0;
  double ms_median = 0, ms_min = 0;
  double samples_per_s = 0;
};

// Empty with a note when CUDA is not built or no device is present.
std::vector<TextureCeilingRecord> measure_texture_ceiling(const std::vector<int>& sizes, int repeats, std::string* note);

}  // namespace fdvr
