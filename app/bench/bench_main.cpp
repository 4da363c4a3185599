// focusdvr-bench: error against run time for every method of the renderer, on a matrix of scenes, image
// sizes and backends, with the machine's own fetch-only ceiling measured in the same run.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "bench_report.h"
#include "bench_runner.h"
#include "platform/error.h"
#include "platform/tool_main.h"
#include "rocking_bench.h"
#include "texture_ceiling.h"

namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

fdvr::ImageSize parse_window(const std::string& text) {
  if (text.empty() || text == "full") return {};
  return fdvr::parse_size(text);
}

int run(int argc, char** argv) {
  CLI::App app{"focusdvr-bench: error against run time per method, scene, image size and backend"};
  fdvr::BenchOptions o;
  o.scene_dir = FOCUSDVR_BENCH_SCENES;
  std::string scenes = "phantom-thesis,ct-angio-avm,engine,bonsai,phantom-large";
  std::string methods =
      "full-focus,stochastic,random,stochastic-no-reflection,full-kernel,progressive-stochastic,full-pipeline";
  std::string progressive = "1,2,4,8,16", sizes = "512x512,1920x1080", backends = "cpu,cuda";
  std::string cpu_window = "full", gpu_window = "full";
  bool quick = false, quiet = false;
  int rocking = 0, rocking_frames = 32;
  double rocking_amplitude = 3.0;
  app.add_option("--scenes", scenes, "comma-separated scene names (files in --scene-dir) or scene file paths");
  app.add_option("--scene-dir", o.scene_dir, "folder of the bench's scene files");
  app.add_option("--data", o.data_dir, "shared data folder that relative volume sources are resolved against");
  app.add_option("--methods", methods, "comma-separated: full-focus, stochastic, random, stochastic-no-reflection, "
                                       "stochastic-coherent, prefiltered, "
                                       "full-kernel, progressive-stochastic, progressive-stochastic-coherent, "
                                       "full-pipeline (DoF + TFBB + FBCC)");
  app.add_option("--progressive", progressive, "frame counts k of progressive-stochastic, comma-separated");
  app.add_option("--sizes", sizes, "comma-separated image sizes WIDTHxHEIGHT");
  app.add_option("--backends", backends, "comma-separated: cpu, cuda (cuda is skipped with a note when absent)");
  app.add_option("--repeats", o.repeats, "timed repeats per cell (the median is reported)")->check(CLI::Range(1, 1000));
  app.add_option("--warmup", o.warmup, "untimed warm-up frames per cell")->check(CLI::Range(1, 100));
  app.add_option("--gt-repeats", o.ground_truth_repeats, "timed repeats of the full-kernel ground truth")
      ->check(CLI::Range(1, 100));
  app.add_option("--cpu-window", cpu_window, "on the CPU render only the central WxH window of each image (or full)");
  app.add_option("--gpu-window", gpu_window, "the same on the GPU");
  app.add_option("--set", o.overrides, "override a key of every scene: dotted.key=value (repeatable)");
  app.add_flag("--variant-overhead", o.variant_overhead, "also measure plain vs every feature on but inactive");
  app.add_flag("--save-images", o.save_images, "write every method's image as PNG under OUT/images");
  app.add_flag("--quick", quick, "a small matrix: 512x512, 3 repeats, k = 1,2,4,8, a 64x64 window on the CPU");
  app.add_flag("--quiet", quiet, "no progress lines on stderr");
  std::string ceiling_sizes = "256,512";
  app.add_option("--texture-ceiling", ceiling_sizes,
                 "volume sizes N (N^3) of the GPU texture microbench run first when a cuda backend is asked for "
                 "(u8, u16, f32; \"none\" to skip)");
  std::string out = "bench-report";
  app.add_option("--out", out, "report folder (report.json, report.md, plots)");
  app.add_option("--rocking", rocking, "instead of the matrix: the kiosk's rocking cache, K poses each converged "
                 "(rocking.json)")->check(CLI::Range(0, 256));
  app.add_option("--rocking-frames", rocking_frames, "progressive frames per rocking pose (render.refine_frames)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--rocking-amplitude", rocking_amplitude, "rocking amplitude, degrees")->check(CLI::Range(0.5, 15.0));
  CLI11_PARSE(app, argc, argv);

  if (quick) {
    if (app.count("--sizes") == 0) sizes = "512x512";
    if (app.count("--repeats") == 0) o.repeats = 3;
    if (app.count("--progressive") == 0) progressive = "1,2,4,8";
    if (app.count("--cpu-window") == 0) cpu_window = "64x64";
  }
  o.verbose = !quiet;
  o.out_dir = out;
  o.scenes = split(scenes);
  std::vector<int> ks;
  for (const std::string& k : split(progressive)) {
    try {
      ks.push_back(std::stoi(k));
    } catch (const std::exception&) {
      throw fdvr::InputError("--progressive: \"" + k + "\" is not a frame count");
    }
  }
  o.methods = fdvr::parse_methods(split(methods), ks);
  for (const std::string& s : split(sizes)) o.sizes.push_back(fdvr::parse_size(s));
  o.backends = split(backends);
  for (const std::string& b : o.backends) fdvr::backend_sm_limit(b);  // throws naming an unknown backend
  o.cpu_window = parse_window(cpu_window);
  o.gpu_window = parse_window(gpu_window);

  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += (i ? " " : "") + std::string(i ? argv[i] : "focusdvr-bench");
  if (rocking > 0) {
    const std::string path =
        fdvr::write_rocking_report(fdvr::run_rocking_bench(o, rocking, rocking_frames, rocking_amplitude), out, cmd);
    std::fprintf(stderr, "focusdvr-bench: rocking report in %s\n", path.c_str());
    return 0;
  }
  fdvr::BenchReport report;
  fdvr::MachineInfo machine = fdvr::probe_machine();
  report.machine = machine;
  report.command_line = cmd;
  if (o.cpu_window.width > 0)
    report.notes.push_back("CPU cells render the central " + cpu_window + " window of each image (2-core budget; "
                           "the full kernel costs up to n_max^2 fetches per step)");
#if FOCUSDVR_BENCH_TEXTURE_CEILING
  // The texture unit's own ceiling, in this process and before the scenes: what the fetch-only path is held to.
  const bool any_cuda = std::any_of(o.backends.begin(), o.backends.end(),
                                    [](const std::string& b) { return b.rfind("cuda", 0) == 0; });
  if (any_cuda && ceiling_sizes != "none") {
    std::vector<int> ns;
    for (const std::string& t : split(ceiling_sizes)) ns.push_back(std::stoi(t));
    std::string note;
    report.texture_ceiling = fdvr::measure_texture_ceiling(ns, o.repeats, &note);
    if (!note.empty()) report.notes.push_back(note);
    for (const auto& t : report.texture_ceiling)
      std::fprintf(stderr, "texture ceiling %s %d^3: %.3f ms, %.3g samples/s\n", t.format.c_str(), t.size, t.ms_median,
                   t.samples_per_s);
  }
#else
  (void)ceiling_sizes;
#endif
  // Scene by scene, rewriting the report after each, so a run stopped by a time limit keeps what it measured.
  int plots = 0;
  for (const std::string& scene : o.scenes) {
    fdvr::BenchOptions one = o;
    one.scenes = {scene};
    fdvr::BenchReport part = fdvr::run_bench(one);
    for (const auto& d : part.machine.devices)
      if (std::find(report.machine.devices.begin(), report.machine.devices.end(), d) == report.machine.devices.end())
        report.machine.devices.push_back(d);
    report.notes.insert(report.notes.end(), part.notes.begin(), part.notes.end());
    report.cells.insert(report.cells.end(), part.cells.begin(), part.cells.end());
    report.ratios.insert(report.ratios.end(), part.ratios.begin(), part.ratios.end());
    report.overheads.insert(report.overheads.end(), part.overheads.begin(), part.overheads.end());
    if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
      char line[128] = {0};
      if (std::fgets(line, sizeof line, f)) report.machine.load_after = std::string(line, std::strcspn(line, "\n"));
      std::fclose(f);
    }
    plots = fdvr::write_report(report, o.out_dir);
  }
  std::fprintf(stderr, "focusdvr-bench: %zu cells, %d plots, report in %s\n", report.cells.size(), plots, out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fdvr::run_tool("focusdvr-bench", [&] { return run(argc, argv); }); }
