#include "rocking_bench.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/scene/rock_pose.h"
#include "app/scene/scene_build.h"
#include "kernels/renderer.h"
#include "platform/error.h"
#include "platform/image/image_io.h"

namespace fdvr {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<RockingBenchRecord> run_rocking_bench(const BenchOptions& o, int poses, int frames, double amplitude) {
  std::vector<RockingBenchRecord> out;
  for (const std::string& name : o.scenes)
    for (const std::string& backend : o.backends) {
      const bool cuda = is_cuda_backend(backend);
      if (cuda && !cuda_backend_available()) continue;
      size_t used_before = 0, used_after = 0, gpu_total = 0;
      const bool measured = cuda && gpu_memory_in_use(&used_before, &gpu_total);
      std::unique_ptr<Renderer> r = make_backend_renderer(backend);
      Scene base = load_bench_scene(name, o);
      Volume v = load_scene_volume(base);
      r->set_volume(v);
      r->set_transfer(build_transfer_table(base, v));
      for (const ImageSize& size : o.sizes) {
        Scene s = base;
        s.quality.width = size.width;
        s.quality.height = size.height;
        // The kiosk's orbit: a target and a distance, so the rock can turn the camera about the focus point.
        float distance = 0.f;
        const Camera c = build_camera(s.camera, v, size.width, size.height, &distance);
        s.camera.target = c.position + c.forward * distance;
        s.camera.distance_mm = distance;
        const float focus = s.lens.focus_mm ? *s.lens.focus_mm : distance;
        RockSettings rs;
        rs.poses = poses;
        rs.amplitude_deg = amplitude;
        RockingBenchRecord rec;
        rec.scene = name;
        rec.backend = backend;
        rec.device = r->device_name();
        rec.size = std::to_string(size.width) + "x" + std::to_string(size.height);
        rec.poses = poses;
        rec.frames_per_pose = frames;
        rec.cache_bytes = double(poses) * size.width * size.height * 4.0;
        rec.gpu_frame_bytes = double(size.width) * size.height * 16.0;
        std::vector<std::vector<unsigned char>> cache(static_cast<size_t>(poses));
        std::vector<double> convert;
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < poses; ++k) {
          Scene ps = s;
          rock_camera(ps.camera, focus, rock_angle_deg(rs, k), rs.axis);
          RenderParams p = build_render_params(ps, v);
          double ms = 0.0;
          for (int f = 0; f < frames; ++f) {
            p.frame = uint32_t(f);
            ms += r->render(p, f > 0);
          }
          rec.pose_ms.push_back(ms);
          const auto c0 = std::chrono::steady_clock::now();
          Image img;
          r->read_image(img);
          std::vector<unsigned char>& px = cache[size_t(k)];
          px.resize(img.pixels.size() * 4);
          for (size_t i = 0; i < img.pixels.size(); ++i) {
            px[i * 4] = to_u8(img.pixels[i].x);
            px[i * 4 + 1] = to_u8(img.pixels[i].y);
            px[i * 4 + 2] = to_u8(img.pixels[i].z);
            px[i * 4 + 3] = 255;
          }
          convert.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count());
          if (o.verbose)
            std::fprintf(stderr, "rocking %s %s %s: pose %d/%d %.1f ms\n", name.c_str(), backend.c_str(),
                         rec.size.c_str(), k + 1, poses, ms);
        }
        rec.fill_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        rec.convert_ms = median_of(convert);
        double sq = 0.0, n = 0.0;
        for (int k = 0; k < poses; ++k) {
          const auto &a = cache[size_t(k)], &b = cache[size_t((k + 1) % poses)];
          for (size_t i = 0; i < a.size(); ++i) sq += (double(a[i]) - b[i]) * (double(a[i]) - b[i]), n += 1.0;
        }
        rec.pose_rms_step = n > 0 ? std::sqrt(sq / n) : 0.0;
        if (measured && gpu_memory_in_use(&used_after, &gpu_total)) {
          rec.gpu_used_before_bytes = double(used_before);
          rec.gpu_used_after_bytes = double(used_after);
          rec.gpu_total_bytes = double(gpu_total);
        }
        out.push_back(rec);
      }
    }
  return out;
}

std::string write_rocking_report(const std::vector<RockingBenchRecord>& records, const std::string& out_dir,
                                 const std::string& command_line) {
  nlohmann::json j;
  j["schema"] = "focusdvr-bench-rocking/1";
  j["command_line"] = command_line;
  j["records"] = nlohmann::json::array();
  for (const RockingBenchRecord& r : records)
    j["records"].push_back({{"scene", r.scene},
                            {"backend", r.backend},
                            {"device", r.device},
                            {"size", r.size},
                            {"poses", r.poses},
                            {"frames_per_pose", r.frames_per_pose},
                            {"pose_ms", r.pose_ms},
                            {"pose_ms_median", median_of(r.pose_ms)},
                            {"fill_ms", r.fill_ms},
                            {"convert_ms_per_pose", r.convert_ms},
                            {"cache_bytes_host", r.cache_bytes},
                            {"gpu_frame_bytes", r.gpu_frame_bytes},
                            {"pose_rms_step_8bit", r.pose_rms_step},
                            {"gpu_used_before_renderer_bytes", r.gpu_used_before_bytes},
                            {"gpu_used_after_fill_bytes", r.gpu_used_after_bytes},
                            {"gpu_total_bytes", r.gpu_total_bytes}});
  std::filesystem::create_directories(out_dir);
  const std::string path = out_dir + "/rocking.json";
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write the rocking report");
  f << j.dump(2) << "\n";
  return path;
}

}  // namespace fdvr
