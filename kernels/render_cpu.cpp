// The CPU backend: the shared ray caster over all pixels, rows spread over threads with OpenMP.
#include <omp.h>

#include <array>
#include <chrono>
#include <stdexcept>

#include "cpu_sampler.h"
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
    return "CPU, " + std::to_string(omp_get_max_threads()) + " threads";
  }
  void set_volume(const Volume& v) override {
    volume_ = &v;
    sampler_ = {v.voxels.data(), v.dims.x, v.dims.y, v.dims.z};
    skip_map_.build_minmax(v);
  }
  void set_transfer(const TransferTable& t) override {
    table_ = t;
    alpha_ds_ = -1.f;
    skip_map_.invalidate();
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
      alpha_.resize(table_.rgb_sigma.size());
      nominal_step_alphas(table_, p.step_mm, alpha_.data());
      alpha_ds_ = p.step_mm;
    }
    tf.alpha_nominal = alpha_.data();
    tf.nominal_ds = p.step_mm;
    const SamplingTables tabs = tables_.view();
    RayCounters total;
    const KernelVariant variant = select_variant(p);
    SkipGridView skip;
    if (p.empty_space_skipping) {
      const float reach = variant.sampling != KernelSampling::None ? p.blur_reach_index : 0.f;
      skip_map_.update(table_);
      skip = skip_map_.view(reach);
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
                cast_ray<CpuSampler, K, decltype(dof)::value, decltype(tfbb)::value, decltype(shade)::value, C>(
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
  CpuSampler sampler_;
  TransferTable table_;
  EmptySpaceMap skip_map_;
  std::vector<float> alpha_;  // per-entry opacity at alpha_ds_
  float alpha_ds_ = -1.f;
  Image frame_;
  std::vector<std::array<double, 4>> sum_;
  int frames_ = 0;
  double sink_ = 0.0;
};

}  // namespace

std::unique_ptr<Renderer> make_cpu_renderer() { return std::make_unique<CpuRenderer>(); }

}  // namespace fdvr
