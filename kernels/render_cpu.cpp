// The CPU backend: full-focus frames go to the SIMD packet caster (cpu_packet.h) over 16 x 16 pixel tiles that
// threads take dynamically; every other frame, and any frame with RenderParams::cpu_reference_path, runs the
// shared per-pixel caster (raycast.h) over rows spread over threads with OpenMP.
#include <omp.h>

#include <array>
#include <chrono>
#include <stdexcept>

#include "cpu_packet.h"
#include "cpu_sampler.h"
#include "prefilter_build.h"
#include "raycast.h"
#include "renderer.h"
#include "sampling_tables.h"
#include "variant_dispatch.h"

namespace fdvr {

namespace {

class CpuRenderer final : public Renderer {
 public:
  CpuRenderer() : tables_(build_sampling_tables(kMaxKernel)) {}
  Backend backend() const override { return Backend::Cpu; }
  std::string device_name() const override {
    return "CPU, " + std::to_string(omp_get_max_threads()) + " threads, SIMD " + packet_caster_target();
  }
  void set_volume(const Volume& v) override {
    volume_ = &v;
    sampler_ = {};
    static_cast<CpuSampler&>(sampler_) = {v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
    prefilter_stamp_.invalidate();
    skip_map_.build_minmax(v);
    volume16_built_ = false;  // built on the first frame the packet caster renders
    direct_.step_mm = -1.f;
    brick32_.clear();
  }
  void set_transfer(const TransferTable& t) override {
    table_ = t;
    prefilter_stamp_.invalidate();
    alpha_ds_ = -1.f;
    skip_map_.invalidate();
    direct_.step_mm = -1.f;
    brick32_.clear();
  }

  double render(const RenderParams& p, bool accumulate, RenderStats* stats) override {
    if (!volume_) throw std::logic_error("render() before set_volume()");
    if (table_.rgb_sigma.size() < 2) throw std::logic_error("render() before set_transfer()");
    if (p.lens.n_max < 1 || p.lens.n_max > kMaxKernel) throw std::invalid_argument("n_max out of range");
    auto start = std::chrono::steady_clock::now();
    const int W = p.camera.width, H = p.camera.height;
    frame_.width = W;
    frame_.height = H;
    frame_.pixels.resize(size_t(W) * size_t(H));
    TransferTableView tf = table_.view();
    if (alpha_ds_ != p.step_mm) {
      rgba_nominal_.resize(table_.rgb_sigma.size());
      nominal_step_rgba(table_, p.step_mm, rgba_nominal_.data());
      alpha_ds_ = p.step_mm;
    }
    tf.rgba_nominal = rgba_nominal_.data();
    tf.nominal_ds = p.step_mm;
    const SamplingTables tabs = tables_.view();
    RayCounters total;
    const KernelVariant variant = select_variant(p);
    SkipGridView skip;
    if (p.empty_space_skipping) {
      const float reach = skip_reach_index(variant, p);
      if (skip_map_.update(table_)) brick32_.clear();
      skip = skip_map_.view(reach);
    }
    if (variant.sampling == KernelSampling::Prefiltered && !prefilter_stamp_.current(p)) {
      build_prefilter_pyramid(*volume_, tf, p, prefilter_);
      prefilter_stamp_.set(p);
      sampler_.prefilter = prefilter_.view();
    }
    if (!p.cpu_reference_path && variant.sampling == KernelSampling::None && !volume16_built_) {
      volume16_.build(*volume_);
      volume16_built_ = true;
    }
    if (volume16_built_ && packet_caster_renders(p, variant, volume16_, tf)) {
      const uint64_t steps = render_packets(p, tf, skip);
      if (stats) {
        stats->rays = uint64_t(W) * uint64_t(H);
        stats->steps = stats->volume_fetches = steps;  // one fetch per step in full focus
        stats->kernel_fetches = 0;
      }
      accumulate_frame(accumulate);
      return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    }
    dispatch_variant(variant, [&](auto k, auto dof, auto tfbb, auto shade) {
      constexpr KernelSampling K = decltype(k)::value;
      auto run = [&](auto count) {
        constexpr bool C = decltype(count)::value;
        uint64_t steps = 0, fetches = 0, kfetches = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : steps, fetches, kfetches)
        for (int y = 0; y < H; ++y) {
          RayCounters cnt;
          for (int x = 0; x < W; ++x)
            frame_.pixels[size_t(y) * size_t(W) + size_t(x)] =
                cast_ray<CpuRayCastSampler, K, decltype(dof)::value, decltype(tfbb)::value, decltype(shade)::value, C>(
                    p, sampler_, tf, tabs, skip, x, y, cnt);
          steps += cnt.steps;
          fetches += cnt.fetches;
          kfetches += cnt.kernel_fetches;
        }
        total.steps = steps;
        total.fetches = fetches;
        total.kernel_fetches = kfetches;
      };
      if (stats) run(std::true_type{});
      else run(std::false_type{});
    });
    if (stats) {
      stats->rays = uint64_t(W) * uint64_t(H);
      stats->steps = total.steps;
      stats->volume_fetches = total.fetches;
      stats->kernel_fetches = total.kernel_fetches;
    }
    accumulate_frame(accumulate);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  double render_fetch_only(const RenderParams& p, uint64_t* steps_out) override {
    if (!volume_) throw std::logic_error("render_fetch_only() before set_volume()");
    auto start = std::chrono::steady_clock::now();
    const int W = p.camera.width, H = p.camera.height;
    uint64_t steps = 0;
    double sink = 0.0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : steps, sink)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) sink += cast_ray_fetch_only(p, sampler_, x, y, steps);
    sink_ = sink;  // keeps the fetches observable so they are not optimized away
    if (steps_out) *steps_out = steps;
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  int frames_accumulated() const override { return frames_; }

  void read_image(Image& out) override {
    out.width = frame_.width;
    out.height = frame_.height;
    out.pixels.resize(sum_.size());
    const float inv = frames_ > 0 ? 1.f / float(frames_) : 0.f;
    for (size_t i = 0; i < sum_.size(); ++i)
      out.pixels[i] = {float(sum_[i][0] * inv), float(sum_[i][1] * inv), float(sum_[i][2] * inv),
                       float(sum_[i][3] * inv)};
    if (frames_ == 1) out.pixels = frame_.pixels;  // exact, no round trip through the sum
  }

 private:
  // Full focus through the packet caster; returns the ray steps taken.
  uint64_t render_packets(const RenderParams& p, const TransferTableView& tf, const SkipGridView& skip) {
    if (direct_.step_mm != p.step_mm) direct_.build(tf, volume16_, p.step_mm);
    if (skip.distance && brick32_.empty()) {
      const std::vector<uint8_t>& dist = skip_map_.distances();
      brick32_.assign(dist.begin(), dist.end());
    }
    PacketFrame f;
    f.p = &p;
    f.vol = &volume16_;
    f.table = &direct_;
    f.skip = skip;
    f.brick_distance = skip.distance ? brick32_.data() : nullptr;
    f.out = frame_.pixels.data();
    // 16 x 16 tiles: on engine and ct-angio-avm at 512^2 faster than 8x8, 32x8, 64x4 and 32x16 (focusdvr-bench
    // full focus, interleaved, this 2-core machine; see results/cpu-vtk-2026-12-15).
    constexpr int TW = 16, TH = 16;
    const int tiles_x = (p.camera.width + TW - 1) / TW;
    const int tiles = tiles_x * ((p.camera.height + TH - 1) / TH);
    uint64_t steps = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : steps)
    for (int t = 0; t < tiles; ++t) {
      const int x0 = (t % tiles_x) * TW, y0 = (t / tiles_x) * TH;
      steps += render_packet_tile(f, x0, y0, x0 + TW, y0 + TH);
    }
    return steps;
  }

  void accumulate_frame(bool accumulate) {
    const size_t n = frame_.pixels.size();
    if (!accumulate || sum_.size() != n) {
      sum_.assign(n, {0.0, 0.0, 0.0, 0.0});
      frames_ = 0;
    }
    for (size_t i = 0; i < n; ++i) {
      const Vec4& c = frame_.pixels[i];
      sum_[i][0] += c.x;
      sum_[i][1] += c.y;
      sum_[i][2] += c.z;
      sum_[i][3] += c.w;
    }
    ++frames_;
  }

  HostSamplingTables tables_;
  const Volume* volume_ = nullptr;
  CpuRayCastSampler sampler_;
  Volume16 volume16_;
  bool volume16_built_ = false;
  DirectTable direct_;               // for the current TF, volume encoding and step (step_mm < 0: stale)
  std::vector<int32_t> brick32_;     // the skip grid's distances for gathers (empty: stale)
  TransferTable table_;
  EmptySpaceMap skip_map_;
  PrefilterPyramid prefilter_;       // for the prefiltered estimator, built on its first frame
  PrefilterStamp prefilter_stamp_;   // what it was built for
  std::vector<Vec4> rgba_nominal_;  // per-entry colour and opacity at alpha_ds_
  float alpha_ds_ = -1.f;
  Image frame_;
  std::vector<std::array<double, 4>> sum_;
  int frames_ = 0;
  double sink_ = 0.0;
};

}  // namespace

std::unique_ptr<Renderer> make_cpu_renderer() { return std::make_unique<CpuRenderer>(); }

}  // namespace fdvr
