// Runs the bench matrix: for every scene, backend and image size, the fetch-only ceiling, every method, the
// errors against the full-kernel ground truth and the thesis's ratios.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/scene/scene.h"
#include "bench_types.h"
#include "kernels/renderer.h"

namespace fdvr {

struct BenchOptions {
  std::vector<std::string> scenes;  // names of files in scene_dir (without .toml) or paths to scene files
  std::string scene_dir;
  std::string data_dir = "../shared/data";
  std::vector<BenchMethod> methods;
  std::vector<ImageSize> sizes;
  std::vector<std::string> backends;
  int repeats = 5, warmup = 1;
  int ground_truth_repeats = 1;       // full kernel: the slowest method by far
  ImageSize cpu_window, gpu_window;   // central window of the image to render; 0x0 = the whole image
  std::vector<std::string> overrides; // dotted.key=value, applied to every scene
  bool variant_overhead = false;
  bool save_images = false;
  std::string out_dir;
  bool verbose = true;
};

// The methods by name; "progressive-stochastic" expands to one method per frame count.
std::vector<BenchMethod> parse_methods(const std::vector<std::string>& names, const std::vector<int>& progressive_frames);
ImageSize parse_size(const std::string& text);
// SMs a backend name asks for: 0 for "cpu" and "cuda", N for "cuda-smN"; throws InputError naming the text.
int backend_sm_limit(const std::string& backend);  // "512x512"; throws InputError naming the text
// The renderer a backend name stands for: "cpu", "cuda" (the whole GPU) or "cuda-smN" (the same renderer confined
// to N SMs by a green context). Throws std::runtime_error naming the problem (no CUDA, no such split).
std::unique_ptr<Renderer> make_backend_renderer(const std::string& backend);
bool is_cuda_backend(const std::string& backend);

// Loads a bench scene: overrides applied, and a relative non-phantom volume source resolved against data_dir.
Scene load_bench_scene(const std::string& name_or_path, const BenchOptions& o, std::string* file_out = nullptr);

BenchReport run_bench(const BenchOptions& o);

}  // namespace fdvr
