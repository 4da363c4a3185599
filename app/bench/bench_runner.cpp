#include "bench_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "app/scene/scene_build.h"
#include "kernels/focal_plane.h"
#include "kernels/lens.h"
#include "kernels/renderer.h"
#include "metrics.h"
#include "platform/error.h"
#include "platform/image/image_io.h"

namespace fdvr {

namespace {

const std::vector<std::string> kMethodNames = {"full-focus", "stochastic", "random", "stochastic-no-reflection",
                                               "stochastic-coherent", "prefiltered",
                                               "full-kernel", "progressive-stochastic",
                                               "progressive-stochastic-coherent", "full-pipeline"};


double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The central w x h window of the image: the same camera with fewer pixels. Rays through pixel (x, y) of the
// window are exactly those of pixel (x + (W - w)/2, y + (H - h)/2) of the whole image when W - w and H - h
// are even (the window is shrunk by one pixel otherwise); the lens keeps the whole image's pixel pitch.
void apply_window(RenderParams& p, ImageSize win) {
  const int W = p.camera.width, H = p.camera.height;
  int w = win.width > 0 ? std::min(win.width, W) : W, h = win.height > 0 ? std::min(win.height, H) : H;
  if ((W - w) % 2) --w;
  if ((H - h) % 2) --h;
  p.camera.width = std::max(w, 1);
  p.camera.height = std::max(h, 1);
}

void blur_levels_at_faces(const RenderParams& p, const Volume& v, int& n_near, int& n_far) {
  float dmin = 3e38f, dmax = -3e38f, kmin = 1.f, kmax = 1.f;
  for (int c = 0; c < 8; ++c) {
    Vec3 idx{c & 1 ? float(v.dims.x) - 0.5f : -0.5f, c & 2 ? float(v.dims.y) - 0.5f : -0.5f,
             c & 4 ? float(v.dims.z) - 0.5f : -0.5f};
    const Vec3 r = v.index_to_patient.point(idx) - p.camera.position;
    float d = dot(r, p.camera.forward);
    // A tilted plane of focus: the corner is seen along its own ray, with that ray's depth scale k.
    const float k = d > 0.f ? 1.f - dot(r, p.camera.right) / d * p.lens.tilt_slope_y -
                                  dot(r, p.camera.up) / d * p.lens.tilt_slope_x
                            : 1.f;
    if (d < dmin) dmin = d, kmin = k;
    if (d > dmax) dmax = d, kmax = k;
  }
  bool dof = select_variant(p).dof;
  n_near = dof ? dof_blur_level(p.lens, dmin, kmin) : 1;
  n_far = dof ? dof_blur_level(p.lens, dmax, kmax) : 1;
}

double time_frames(Renderer& r, RenderParams p, int frames) {
  double ms = 0.0;
  for (int k = 0; k < frames; ++k) {
    p.frame = uint32_t(k);
    ms += r.render(p, k > 0);
  }
  return ms;
}

double max_abs_diff(const Image& a, const Image& b) {
  if (a.pixels.size() != b.pixels.size()) return INFINITY;
  double m = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const Vec4 &x = a.pixels[i], &y = b.pixels[i];
    m = std::max({m, double(std::fabs(x.x - y.x)), double(std::fabs(x.y - y.y)), double(std::fabs(x.z - y.z)),
                  double(std::fabs(x.w - y.w))});
  }
  return m;
}

std::string size_text(ImageSize s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

std::string scene_name(const std::string& name_or_path) {
  return std::filesystem::path(name_or_path).stem().string();
}

void log(const BenchOptions& o, const std::string& line) {
  if (o.verbose) std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace

int backend_sm_limit(const std::string& backend) {
  if (backend == "cpu" || backend == "cuda") return 0;
  const std::string prefix = "cuda-sm";
  if (backend.rfind(prefix, 0) == 0 && backend.size() > prefix.size() && backend.size() <= prefix.size() + 4 &&
      backend.find_first_not_of("0123456789", prefix.size()) == std::string::npos) {
    const int n = std::stoi(backend.substr(prefix.size()));
    if (n >= 1) return n;
  }
  throw InputError("unknown backend \"" + backend + "\" (cpu, cuda, or cuda-smN: the GPU confined to N SMs)");
}

bool is_cuda_backend(const std::string& backend) { return backend.rfind("cuda", 0) == 0; }

std::unique_ptr<Renderer> make_backend_renderer(const std::string& backend) {
  RendererOptions ropt;
  ropt.gpu_sm_limit = backend_sm_limit(backend);
  return make_renderer(is_cuda_backend(backend) ? Backend::Cuda : Backend::Cpu, ropt);
}

ImageSize parse_size(const std::string& text) {
  ImageSize s;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> s.width >> x >> s.height) || x != 'x' || s.width < 1 || s.height < 1 || s.width > 16384 ||
      s.height > 16384 || !in.eof())
    throw InputError("image size \"" + text + "\" is not WIDTHxHEIGHT (1..16384 each), e.g. 512x512");
  return s;
}

std::vector<BenchMethod> parse_methods(const std::vector<std::string>& names, const std::vector<int>& progressive) {
  std::vector<BenchMethod> out;
  for (const std::string& n : names) {
    if (std::find(kMethodNames.begin(), kMethodNames.end(), n) == kMethodNames.end()) {
      std::string known;
      for (const auto& k : kMethodNames) known += (known.empty() ? "" : ", ") + k;
      throw InputError("unknown method \"" + n + "\" (known: " + known + ")");
    }
    if (n.rfind("progressive-", 0) == 0) {
      for (int k : progressive) {
        if (k < 1 || k > 65536) throw InputError("progressive frame count " + std::to_string(k) + " is not in 1..65536");
        out.push_back({n, n.substr(std::string("progressive-").size()), k});
      }
    } else if (n == "full-pipeline") {
      out.push_back({n, "stochastic", 1, true});
    } else {
      out.push_back({n, n == "full-focus" ? "off" : n, 1});
    }
  }
  return out;
}

Scene load_bench_scene(const std::string& name_or_path, const BenchOptions& o, std::string* file_out) {
  std::string file = name_or_path;
  if (!std::filesystem::exists(file)) file = (std::filesystem::path(o.scene_dir) / (name_or_path + ".toml")).string();
  if (!std::filesystem::exists(file))
    throw InputError("scene \"" + name_or_path + "\": neither a file nor a scene in " + o.scene_dir);
  std::string text = apply_overrides(read_scene_text(file), o.overrides);
  // Parsed once without an origin so a relative volume source stays as written: bench scenes name their
  // scans relative to the data folder, not to the scene file.
  Scene probe = parse_scene_text(text, "");
  Scene s = parse_scene_text(text, file);
  const std::string& src = probe.volume.source;
  if (src.rfind("phantom:", 0) != 0 && std::filesystem::path(src).is_relative())
    s.volume.source = (std::filesystem::path(o.data_dir) / src).lexically_normal().string();
  if (file_out) *file_out = file;
  return s;
}

BenchReport run_bench(const BenchOptions& o) {
  BenchReport report;
  if (o.save_images) std::filesystem::create_directories(std::filesystem::path(o.out_dir) / "images");
  std::map<std::string, uint64_t> cpu_steps;  // scene|method|frames|size|window -> CPU step count

  for (const std::string& scene_arg : o.scenes) {
    std::string file;
    Scene scene = load_bench_scene(scene_arg, o, &file);
    const std::string name = scene_name(scene_arg);
    log(o, "scene " + name + ": loading " + scene.volume.source);
    if (scene.volume.source.rfind("phantom:", 0) != 0 && !std::filesystem::exists(scene.volume.source)) {
      report.notes.push_back("scene " + name + " skipped: " + scene.volume.source + " not found (give --data DIR)");
      log(o, report.notes.back());
      continue;
    }
    Volume volume = load_scene_volume(scene);
    TransferTable table = build_transfer_table(scene, volume);

    for (const std::string& backend_name : o.backends) {
      const bool cuda = is_cuda_backend(backend_name);
      std::string why;
      if (cuda && !cuda_backend_available(&why)) {
        report.notes.push_back(backend_name + " backend skipped for scene " + name + ": " + why);
        log(o, report.notes.back());
        continue;
      }
      std::unique_ptr<Renderer> renderer;
      try {
        renderer = make_backend_renderer(backend_name);
      } catch (const std::runtime_error& e) {
        if (backend_sm_limit(backend_name) == 0) throw;
        report.notes.push_back(backend_name + " backend skipped for scene " + name + ": " + e.what());
        log(o, report.notes.back());
        continue;
      }
      renderer->set_volume(volume);
      renderer->set_transfer(table);
      const std::string device = renderer->device_name();
      if (std::find(report.machine.devices.begin(), report.machine.devices.end(), device) == report.machine.devices.end())
        report.machine.devices.push_back(device);
      const ImageSize window = cuda ? o.gpu_window : o.cpu_window;

      for (const ImageSize& size : o.sizes) {
        Scene sized = scene;
        sized.quality.width = size.width;
        sized.quality.height = size.height;
        auto params_for = [&](const std::string& dof_mode, bool full_pipeline = false) {
          Scene s = sized;
          s.effects.dof = dof_mode;
          if (full_pipeline) {
            s.effects.tfbb = true;
            s.effects.fbcc = FbccMode::GradientRedBlue;
          }
          RenderParams p = build_render_params(s, volume);
          apply_window(p, window);
          return p;
        };
        RenderParams ff = params_for("off");
        const ImageSize rendered{ff.camera.width, ff.camera.height};
        const bool windowed = rendered.width != size.width || rendered.height != size.height;
        const std::string where = name + " " + backend_name + " " + size_text(size) +
                                  (windowed ? " (window " + size_text(rendered) + ")" : "");

        CellRecord base;
        base.scene = name;
        base.scene_file = file;
        base.volume_source = volume.source;
        base.volume_units = volume.units;
        base.dims[0] = volume.dims.x, base.dims[1] = volume.dims.y, base.dims[2] = volume.dims.z;
        base.backend = backend_name;
        base.device = device;
        base.image = size;
        base.rendered = rendered;
        base.window = windowed;
        base.step_mm = ff.step_mm;
        base.samples_per_ray = scene.quality.samples_per_ray;
        base.aperture_mm = ff.lens.aperture_mm;
        base.focus_mm = ff.lens.focus_mm;
        base.n_max = ff.lens.n_max;

        // The ceiling: the same rays with nothing but trilinear fetches.
        CellRecord ceiling = base;
        ceiling.method = "fetch-only";
        ceiling.variant = "fetch-only";
        ceiling.warmup = o.warmup;
        ceiling.repeats = o.repeats;
        uint64_t fetch_steps = 0;
        for (int i = 0; i < o.warmup; ++i) renderer->render_fetch_only(ff, &fetch_steps);
        for (int i = 0; i < o.repeats; ++i) ceiling.ms.push_back(renderer->render_fetch_only(ff, &fetch_steps));
        ceiling.ms_median = median(ceiling.ms);
        ceiling.ms_min = *std::min_element(ceiling.ms.begin(), ceiling.ms.end());
        ceiling.steps = fetch_steps;
        ceiling.steps_source = "fetch-only";
        ceiling.samples_per_s = double(fetch_steps) / (ceiling.ms_median * 1e-3);
        ceiling.fraction_of_ceiling = 1.0;
        log(o, where + ": fetch-only " + std::to_string(ceiling.ms_median) + " ms");

        std::vector<CellRecord> cells;
        std::vector<Image> images;
        int reference = -1;
        for (const BenchMethod& m : o.methods) {
          CellRecord c = base;
          c.method = m.name;
          c.frames = m.frames;
          RenderParams p = params_for(m.dof_mode, m.full_pipeline);
          c.variant = select_variant(p).name();
          blur_levels_at_faces(p, volume, c.n_near, c.n_far);
          const bool gt = m.name == "full-kernel";
          c.repeats = gt ? o.ground_truth_repeats : o.repeats;
          // The first frame renders with step counters (CPU) and also serves as the warm-up; the timed
          // repeats run the counter-free variant.
          RenderStats stats;
          p.frame = 0;
          renderer->render(p, false, &stats);
          c.warmup = 1;
          for (int i = 1; i < (gt ? 1 : o.warmup); ++i, ++c.warmup) time_frames(*renderer, p, 1);
          for (int i = 0; i < c.repeats; ++i) c.ms.push_back(time_frames(*renderer, p, m.frames));
          Image img;
          renderer->read_image(img);
          c.ms_median = median(c.ms);
          c.ms_min = *std::min_element(c.ms.begin(), c.ms.end());
          const std::string key = name + "|" + m.name + "|" + size_text(size) + "|" + size_text(rendered);
          if (stats.steps > 0) {
            c.steps = stats.steps;
            c.steps_source = "render-stats";
            c.volume_fetches = stats.volume_fetches;
            c.kernel_fetches = stats.kernel_fetches;
            if (!cuda) cpu_steps[key] = stats.steps;
          } else if (cpu_steps.count(key)) {
            c.steps = cpu_steps[key];
            c.steps_source = "cpu-render-stats";
          } else {
            c.steps = fetch_steps;
            c.steps_source = "fetch-only";
          }
          // Steps per second of one frame's work (a progressive cell does `frames` frames of it).
          c.samples_per_s = double(c.steps) * double(m.frames) / (c.ms_median * 1e-3);
          c.fraction_of_ceiling = c.samples_per_s / ceiling.samples_per_s;
          if (windowed) c.note = "central window " + size_text(rendered) + " of " + size_text(size);
          if (gt) reference = int(cells.size());
          log(o, where + ": " + m.name + (m.frames > 1 ? " x" + std::to_string(m.frames) : "") + " " +
                     std::to_string(c.ms_median) + " ms");
          if (o.save_images) {
            std::string png = name + "-" + backend_name + "-" + size_text(size) + "-" + m.name +
                              (m.name.rfind("progressive-", 0) == 0 ? "-" + std::to_string(m.frames) : "") + ".png";
            write_image(img, (std::filesystem::path(o.out_dir) / "images" / png).string());
          }
          cells.push_back(c);
          images.push_back(std::move(img));
        }
        if (reference >= 0) {
          for (size_t i = 0; i < cells.size(); ++i) {
            if (int(i) == reference || o.methods[i].full_pipeline) continue;
            cells[i].has_error = true;
            cells[i].psnr_db = psnr_db(images[i], images[size_t(reference)]);
            cells[i].ssim = ssim(images[i], images[size_t(reference)]);
            cells[i].rmse = std::sqrt(mean_squared_error(images[i], images[size_t(reference)]));
          }
        }
        report.cells.push_back(ceiling);
        RatioRecord ratio;
        ratio.scene = name;
        ratio.backend = backend_name;
        ratio.image = size;
        ratio.rendered = rendered;
        for (const CellRecord& c : cells) {
          if (c.method == "full-focus") ratio.full_focus_ms = c.ms_median;
          if (c.method == "stochastic") ratio.stochastic_ms = c.ms_median;
          if (c.method == "full-kernel") {
            ratio.full_kernel_ms = c.ms_median;
            if (c.steps > 0 && c.volume_fetches > 0)
              ratio.full_kernel_fetches_per_step = double(c.volume_fetches) / double(c.steps);
            if (c.steps > 0 && c.kernel_fetches > 0)
              ratio.full_kernel_points_per_step = double(c.kernel_fetches) / double(c.steps);
          }
          if (c.method == "full-pipeline") ratio.full_pipeline_ms = c.ms_median;
          report.cells.push_back(c);
        }
        if (ratio.stochastic_ms > 0) {
          if (ratio.full_focus_ms > 0) ratio.dof_share_of_full_focus = ratio.full_focus_ms / ratio.stochastic_ms;
          if (ratio.full_kernel_ms > 0) ratio.stochastic_over_full_kernel = ratio.full_kernel_ms / ratio.stochastic_ms;
          if (ratio.full_pipeline_ms > 0) ratio.full_pipeline_share_of_dof = ratio.stochastic_ms / ratio.full_pipeline_ms;
          report.ratios.push_back(ratio);
        }

        if (o.variant_overhead) {
          // Plain full focus against the same frame with every feature switched on but inactive: DoF on with
          // an in-focus band wider than the volume (every sample n = 1), TFBB on with every material at blur 1,
          // FBCC none. And DoF on with aperture 0, which the dispatcher must turn into the plain variant.
          // Built through the scene, as a user's scene with these settings would be: build_render_params then
          // sizes the blur margin and the skipping dilation from the blur that really occurs (none).
          Scene inactive = sized;
          for (Material& mat : inactive.tf.materials) mat.blur = 1;
          inactive.effects.dof = "stochastic";
          inactive.effects.tfbb = true;
          inactive.effects.fbcc = FbccMode::None;
          inactive.lens.half_range_mm = 1e7f;  // the scene format's largest in-focus band: every sample n = 1
          if (!(inactive.lens.aperture_mm > 0.f)) inactive.lens.aperture_mm = 40.f;
          TransferTable inactive_table = build_transfer_table(inactive, volume);
          RenderParams full = build_render_params(inactive, volume);
          apply_window(full, window);
          Scene zero = inactive;
          zero.lens.aperture_mm = 0.f;
          RenderParams dispatch = build_render_params(zero, volume);
          apply_window(dispatch, window);
          renderer->set_transfer(inactive_table);
          OverheadRecord oh;
          oh.scene = name;
          oh.backend = backend_name;
          oh.image = size;
          oh.rendered = rendered;
          oh.plain_variant = select_variant(ff).name();
          oh.full_variant = select_variant(full).name();
          oh.dispatch_variant = select_variant(dispatch).name();
          Image plain_img, full_img, dispatch_img;
          std::vector<double> tp, tf, td;
          for (int i = 0; i < o.warmup; ++i) {
            time_frames(*renderer, ff, 1);
            time_frames(*renderer, full, 1);
            time_frames(*renderer, dispatch, 1);
          }
          // Interleaved so that drifts of the machine (clocks, other load) hit all three alike.
          for (int i = 0; i < o.repeats; ++i) {
            tp.push_back(time_frames(*renderer, ff, 1));
            if (i == 0) renderer->read_image(plain_img);
            tf.push_back(time_frames(*renderer, full, 1));
            if (i == 0) renderer->read_image(full_img);
            td.push_back(time_frames(*renderer, dispatch, 1));
            if (i == 0) renderer->read_image(dispatch_img);
          }
          renderer->set_transfer(table);
          oh.plain_ms = median(tp);
          oh.full_ms = median(tf);
          oh.dispatch_ms = median(td);
          oh.overhead_percent = 100.0 * (oh.full_ms / oh.plain_ms - 1.0);
          oh.dispatch_overhead_percent = 100.0 * (oh.dispatch_ms / oh.plain_ms - 1.0);
          oh.max_abs_diff = max_abs_diff(plain_img, full_img);
          oh.dispatch_max_abs_diff = max_abs_diff(plain_img, dispatch_img);
          log(o, where + ": variant overhead " + std::to_string(oh.overhead_percent) + " %");
          report.overheads.push_back(oh);
        }
      }
    }
  }
  return report;
}

}  // namespace fdvr
