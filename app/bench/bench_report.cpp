#include "bench_report.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "platform/error.h"

namespace fdvr {

namespace {

std::string fmt(double v, int digits = 3) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string sci(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string size_text(ImageSize s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

nlohmann::json size_json(ImageSize s) { return {s.width, s.height}; }

// JSON has no infinity: identical images (PSNR +inf) are written as null with the SSIM still present.
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string method_label(const CellRecord& c) {
  return c.method.rfind("progressive-", 0) == 0 ? c.method + " k=" + std::to_string(c.frames) : c.method;
}

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  if (!f) throw InputError(p.string() + ": cannot write the report file");
  f << text;
}

}  // namespace

MachineInfo probe_machine() {
  MachineInfo m;
  std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  m.date = date;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      m.cpu_model = line.substr(line.find(':') + 2);
      break;
    }
  std::ifstream load("/proc/loadavg");
  std::getline(load, m.load_before);
  m.threads = omp_get_max_threads();
  m.hardware_threads = int(std::thread::hardware_concurrency());
#if defined(__clang__)
  m.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  m.compiler = "gcc " __VERSION__;
#endif
  return m;
}

std::string report_json(const BenchReport& r) {
  nlohmann::json j;
  j["schema"] = "focusdvr-bench/1";
  j["machine"] = {{"date", r.machine.date}, {"cpu_model", r.machine.cpu_model}, {"omp_threads", r.machine.threads},
                  {"hardware_threads", r.machine.hardware_threads}, {"compiler", r.machine.compiler},
                  {"devices", r.machine.devices},
                  {"loadavg_before", r.machine.load_before}, {"loadavg_after", r.machine.load_after}};
  j["command_line"] = r.command_line;
  j["notes"] = r.notes;
  nlohmann::json cells = nlohmann::json::array();
  for (const CellRecord& c : r.cells) {
    nlohmann::json e;
    e["scene"] = c.scene;
    e["scene_file"] = c.scene_file;
    e["volume"] = {{"source", c.volume_source}, {"units", c.volume_units}, {"dims", {c.dims[0], c.dims[1], c.dims[2]}}};
    e["backend"] = c.backend;
    e["device"] = c.device;
    e["method"] = c.method;
    e["frames"] = c.frames;
    e["variant"] = c.variant;
    e["image"] = size_json(c.image);
    e["rendered"] = size_json(c.rendered);
    e["window"] = c.window;
    e["step_mm"] = c.step_mm;
    e["samples_per_ray_setting"] = c.samples_per_ray;
    e["lens"] = {{"aperture_mm", c.aperture_mm}, {"focus_mm", c.focus_mm}, {"n_max", c.n_max},
                 {"n_at_near_corner", c.n_near}, {"n_at_far_corner", c.n_far}};
    e["warmup"] = c.warmup;
    e["repeats"] = c.repeats;
    e["ms"] = c.ms;
    e["ms_median"] = c.ms_median;
    e["ms_min"] = c.ms_min;
    e["steps"] = c.steps;
    e["steps_source"] = c.steps_source;
    if (c.volume_fetches) e["volume_fetches"] = c.volume_fetches;
    if (c.kernel_fetches) e["kernel_fetches"] = c.kernel_fetches;
    e["samples_per_s"] = c.samples_per_s;
    e["fraction_of_ceiling"] = c.fraction_of_ceiling;
    if (c.has_error)
      e["error"] = {{"reference", "full-kernel"}, {"psnr_db", finite_or_null(c.psnr_db)}, {"ssim", c.ssim},
                    {"rmse", c.rmse}};
    else
      e["error"] = nullptr;
    if (!c.note.empty()) e["note"] = c.note;
    cells.push_back(e);
  }
  j["cells"] = cells;
  nlohmann::json ratios = nlohmann::json::array();
  for (const RatioRecord& q : r.ratios)
    ratios.push_back({{"scene", q.scene}, {"backend", q.backend}, {"image", size_json(q.image)},
                      {"rendered", size_json(q.rendered)}, {"full_focus_ms", q.full_focus_ms},
                      {"stochastic_ms", q.stochastic_ms}, {"full_kernel_ms", q.full_kernel_ms},
                      {"dof_share_of_full_focus", q.dof_share_of_full_focus},
                      {"stochastic_over_full_kernel", q.stochastic_over_full_kernel},
                      {"full_pipeline_ms", q.full_pipeline_ms},
                      {"full_kernel_fetches_per_step", q.full_kernel_fetches_per_step},
                      {"full_kernel_points_per_step", q.full_kernel_points_per_step},
                      {"full_pipeline_share_of_dof", q.full_pipeline_share_of_dof}});
  j["ratios"] = ratios;
  nlohmann::json oh = nlohmann::json::array();
  for (const OverheadRecord& o : r.overheads)
    oh.push_back({{"scene", o.scene}, {"backend", o.backend}, {"image", size_json(o.image)},
                  {"rendered", size_json(o.rendered)}, {"plain_variant", o.plain_variant},
                  {"full_variant", o.full_variant}, {"dispatch_variant", o.dispatch_variant},
                  {"plain_ms", o.plain_ms}, {"full_ms", o.full_ms}, {"dispatch_ms", o.dispatch_ms},
                  {"overhead_percent", o.overhead_percent}, {"dispatch_overhead_percent", o.dispatch_overhead_percent},
                  {"max_abs_diff", o.max_abs_diff}, {"dispatch_max_abs_diff", o.dispatch_max_abs_diff}});
  j["variant_overhead"] = oh;
  nlohmann::json tc = nlohmann::json::array();
  for (const TextureCeilingRecord& t : r.texture_ceiling)
    tc.push_back({{"format", t.format}, {"size", t.size}, {"rays", {t.rays_w, t.rays_h}}, {"steps", t.steps},
                  {"ms_median", t.ms_median}, {"ms_min", t.ms_min}, {"samples_per_s", t.samples_per_s}});
  j["texture_ceiling"] = tc;
  return j.dump(2) + "\n";
}

std::string report_markdown(const BenchReport& r) {
  std::ostringstream s;
  s << "# focusdvr-bench report\n\n";
  s << "- date: " << r.machine.date << "\n- CPU: " << r.machine.cpu_model << " (" << r.machine.hardware_threads
    << " hardware threads, " << r.machine.threads << " OpenMP threads)\n";
  for (const auto& d : r.machine.devices) s << "- device: " << d << "\n";
  s << "- load average (/proc/loadavg) before: " << r.machine.load_before << "; after: " << r.machine.load_after << "\n";
  s << "- compiler: " << r.machine.compiler << "\n- command: `" << r.command_line << "`\n";
  for (const auto& n : r.notes) s << "- note: " << n << "\n";
  s << "\nTimes are medians over the repeats after warm-up, for the rays actually cast (`rendered`: the whole image "
       "or its central window). Error is against the full-kernel ground truth of the same rays. Samples are ray "
       "steps, counted by the method's own kernel (GPU: its counting twin, an extra untimed launch); `% ceiling` is "
       "samples/s over the fetch-only kernel's samples/s on the same rays.\n\n";
  s << "| scene | backend | image | rendered | method | variant | n near/far | ms | min ms | samples/s | % ceiling | PSNR dB | SSIM |\n";
  s << "|---|---|---|---|---|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (const CellRecord& c : r.cells) {
    s << "| " << c.scene << " | " << c.backend << " | " << size_text(c.image) << " | " << size_text(c.rendered) << " | "
      << method_label(c) << " | " << c.variant << " | " << c.n_near << "/" << c.n_far << " | " << fmt(c.ms_median, 2)
      << " | " << fmt(c.ms_min, 2) << " | " << sci(c.samples_per_s) << (c.steps_source == "fetch-only" && c.method != "fetch-only" ? "*" : "")
      << " | " << fmt(100.0 * c.fraction_of_ceiling, 1) << " | "
      << (c.has_error ? fmt(c.psnr_db, 2) : "") << " | " << (c.has_error ? fmt(c.ssim, 4) : "") << " |\n";
  }
  s << "\n(*: steps counted by the fetch-only kernel for the same rays, no early termination: an upper bound.)\n";
  if (!r.ratios.empty()) {
    s << "\n## The thesis's ratios\n\nDoF share = full-focus ms / stochastic ms (thesis: 40-75%, 50.1% on 256^3); "
         "speed-up = full-kernel ms / stochastic ms (thesis: 268x); pipeline share = stochastic ms / full-pipeline "
         "(DoF + TFBB + FBCC) ms (thesis: 60-75%). Full-kernel points per step: its kernel points over its steps, "
         "the mean n^2 of its work (n = 1 steps count 0; thesis scene about 535); fetches per step: the texture "
         "fetches it really made, fewer where skipping leaves out points in empty bricks.\n\n";
    s << "| scene | backend | image | rendered | full focus ms | stochastic ms | full kernel ms | DoF share % | stochastic / full kernel | pipeline share % | full-kernel points/step | fetches/step |\n";
    s << "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const RatioRecord& q : r.ratios)
      s << "| " << q.scene << " | " << q.backend << " | " << size_text(q.image) << " | " << size_text(q.rendered)
        << " | " << (q.full_focus_ms > 0 ? fmt(q.full_focus_ms, 2) : "") << " | " << fmt(q.stochastic_ms, 2) << " | "
        << (q.full_kernel_ms > 0 ? fmt(q.full_kernel_ms, 2) : "")
        << " | " << (q.dof_share_of_full_focus > 0 ? fmt(100.0 * q.dof_share_of_full_focus, 1) : "") << " | "
        << (q.stochastic_over_full_kernel > 0 ? fmt(q.stochastic_over_full_kernel, 1) + "x" : "") << " | "
        << (q.full_pipeline_share_of_dof > 0 ? fmt(100.0 * q.full_pipeline_share_of_dof, 1) : "") << " | "
        << (q.full_kernel_points_per_step > 0 ? fmt(q.full_kernel_points_per_step, 1) : "") << " | "
        << (q.full_kernel_fetches_per_step > 0 ? fmt(q.full_kernel_fetches_per_step, 1) : "") << " |\n";
  }
  if (!r.texture_ceiling.empty()) {
    s << "\n## Texture ceiling (same process)\n\nTrilinear fetches along coherent rays (1024x1024 rays, 0.5-voxel "
         "steps, 4 independent fetches per thread, no atomics) through a 3D texture of N^3 voxels.\n\n"
         "| format | N | ms | samples/s |\n|---|---:|---:|---:|\n";
    for (const TextureCeilingRecord& t : r.texture_ceiling)
      s << "| " << t.format << " | " << t.size << " | " << fmt(t.ms_median, 3) << " | " << sci(t.samples_per_s) << " |\n";
    // The renderer's fetch-only path (its own rays through its own u16 texture) against the microbench of the
    // same format at the nearest size.
    s << "\n| scene | backend | rendered | fetch-only samples/s | u16 ceiling (N) | % of ceiling |\n"
         "|---|---|---|---:|---:|---:|\n";
    for (const CellRecord& c : r.cells) {
      if (c.method != "fetch-only" || c.backend.rfind("cuda", 0) != 0) continue;
      const int dim = std::max({c.dims[0], c.dims[1], c.dims[2]});
      const TextureCeilingRecord* best = nullptr;
      for (const TextureCeilingRecord& t : r.texture_ceiling)
        if (t.format == "u16" && (!best || std::abs(t.size - dim) < std::abs(best->size - dim))) best = &t;
      if (!best) continue;
      s << "| " << c.scene << " | " << c.backend << " | " << size_text(c.rendered) << " | " << sci(c.samples_per_s)
        << " | " << sci(best->samples_per_s) << " (" << best->size << ") | "
        << fmt(100.0 * c.samples_per_s / best->samples_per_s, 1) << " |\n";
    }
  }
  if (!r.overheads.empty()) {
    s << "\n## Variant overhead\n\nA full-focus frame through the plain variant against the same frame with every "
         "feature on but inactive (DoF with an in-focus band wider than the volume, TFBB with every material at "
         "blur 1, FBCC none), and against DoF on with aperture 0 (the dispatcher must pick the plain variant). "
         "Target: at most 2%.\n\n";
    s << "| scene | backend | rendered | plain ms | full variant | full ms | overhead % | max diff | aperture-0 variant | ms | overhead % | max diff |\n";
    s << "|---|---|---|---:|---|---:|---:|---:|---|---:|---:|---:|\n";
    for (const OverheadRecord& o : r.overheads)
      s << "| " << o.scene << " | " << o.backend << " | " << size_text(o.rendered) << " | " << fmt(o.plain_ms, 2)
        << " | " << o.full_variant << " | " << fmt(o.full_ms, 2) << " | " << fmt(o.overhead_percent, 1) << " | "
        << sci(o.max_abs_diff) << " | " << o.dispatch_variant << " | " << fmt(o.dispatch_ms, 2) << " | "
        << fmt(o.dispatch_overhead_percent, 1) << " | " << sci(o.dispatch_max_abs_diff) << " |\n";
  }
  return s.str();
}

int write_report(const BenchReport& r, const std::string& out_dir) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  write_file(fs::path(out_dir) / "report.json", report_json(r));
  write_file(fs::path(out_dir) / "report.md", report_markdown(r));

  // One plot per scene, backend and image size: RMSE against frame time, one series per method
  // (progressive frames as one line), both axes logarithmic.
  std::map<std::string, std::vector<const CellRecord*>> groups;
  for (const CellRecord& c : r.cells)
    if (c.has_error && c.rmse > 0 && c.ms_median > 0)
      groups[c.scene + "-" + c.backend + "-" + size_text(c.image)].push_back(&c);
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  int drawn = 0;
  for (const auto& [group, cells] : groups) {
    std::map<std::string, std::vector<const CellRecord*>> series;
    for (const CellRecord* c : cells) series[c->method].push_back(c);
    std::ostringstream dat, gp;
    dat << "# " << group << ": ms_median rmse psnr_db ssim frames\n";
    std::vector<std::string> names;
    for (const auto& [method, pts] : series) {
      dat << "# " << method << "\n";
      for (const CellRecord* c : pts)
        dat << c->ms_median << " " << c->rmse << " " << c->psnr_db << " " << c->ssim << " " << c->frames << "\n";
      dat << "\n\n";
      names.push_back(method);
    }
    const std::string stem = "plot-" + group;
    gp << "set terminal pngcairo size 900,600 noenhanced\nset output '" << stem << ".png'\n"
       << "set title 'error against time: " << group << " (" << size_text(cells.front()->rendered)
       << " rays)'\nset logscale xy\nset xlabel 'time per image (ms)'\nset ylabel 'RMSE against full kernel'\n"
       << "set grid\nset key outside right\n";
    double lo = 1e300, hi = 0;
    for (const CellRecord& c : r.cells)
      if ((c.has_error || c.method == "full-kernel") && c.scene + "-" + c.backend + "-" + size_text(c.image) == group &&
          c.ms_median > 0)
        lo = std::min(lo, c.ms_median), hi = std::max(hi, c.ms_median);
    gp << "set xrange [" << lo / 1.5 << ":" << hi * 1.5 << "]\n";
    for (const CellRecord& c : r.cells)
      if (c.method == "full-kernel" && c.scene + "-" + c.backend + "-" + size_text(c.image) == group)
        gp << "set arrow from " << c.ms_median << ", graph 0 to " << c.ms_median
           << ", graph 1 nohead dashtype 2\nset label 'full kernel (reference)' at " << c.ms_median
           << ", graph 0.95 right offset -0.5,0\n";
    gp << "plot ";
    for (size_t i = 0; i < names.size(); ++i)
      gp << (i ? ", \\\n     " : "") << "'" << stem << ".dat' index " << i << " using 1:2 with linespoints pt " << (i + 4)
         << " title '" << names[i] << "'";
    gp << "\n";
    write_file(fs::path(out_dir) / (stem + ".dat"), dat.str());
    write_file(fs::path(out_dir) / (stem + ".gp"), gp.str());
    if (have_gnuplot) {
      std::string cmd = "cd '" + out_dir + "' && gnuplot '" + stem + ".gp'";
      if (std::system(cmd.c_str()) == 0) ++drawn;
    }
  }
  return drawn;
}

}  // namespace fdvr
