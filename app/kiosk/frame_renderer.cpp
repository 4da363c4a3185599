#include "frame_renderer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "app/scene/scene_build.h"

namespace fdvr {

namespace {
// The kind of frame whose skipping choice is kept (skip_choice.h): the variant and transfer function decide what
// can be skipped, and the work (pixels per step factor) in steps of sqrt(2) how much the brick look-ups cost.
std::string skip_key(const KernelVariant& variant, const std::string& table_key, double work) {
  const int size_class = int(std::lround(2.0 * std::log2(std::max(work, 1.0))));
  return variant.name() + "|" + table_key + "|" + std::to_string(size_class);
}
}  // namespace

FrameRenderer::FrameRenderer(const std::string& backend, double target_ms, float min_scale, float max_step_factor)
    : renderer_(make_renderer(backend == "cuda" ? Backend::Cuda : Backend::Cpu)),
      quality_(target_ms, min_scale, max_step_factor) {}

void FrameRenderer::set_volume(const Volume& volume) {
  renderer_->set_volume(volume);
  table_key_.clear();
}

RenderedFrame FrameRenderer::render(const FrameRequest& req, const QualityLevel& level, const Volume& volume,
                                    GlPresenter& presenter) {
  RenderedFrame f;
  f.params = build_render_params(req.scene, volume);
  int accumulated = req.accumulated;
  if (ensure_table(req.table_key, req.scene, volume)) accumulated = 0;
  f.params.step_mm *= level.step_factor;
  const bool accumulate = !req.moving && accumulated > 0;
  f.params.frame = req.moving ? uint32_t(req.frame_index) : uint32_t(accumulated);
  // "auto" skipping: this kind of frame renders the faster way, as timed so far. Not for the still frames of a
  // stochastic method: there skipping decides which steps draw kernel points (the same statistics, other noise), and
  // a still view must converge to one reproducible image, the one the rocking cache, a screenshot and a one-shot
  // render of the same view give. Moving frames are transient, and deterministic variants never change with it.
  const KernelVariant variant = select_variant(f.params);
  const bool deterministic =
      variant.sampling == KernelSampling::None || variant.sampling == KernelSampling::FullKernel;
  const bool auto_skip =
      req.scene.quality.empty_space_skipping == SkipMode::Auto && (req.moving || deterministic);
  const double pixels_per_step = double(f.params.camera.width) * double(f.params.camera.height) / level.step_factor;
  std::string key;
  if (auto_skip) {
    key = skip_key(variant, req.table_key, pixels_per_step);
    f.params.empty_space_skipping = skip_choice_.next(key);
  }
  auto work = [&] { f.render_ms = renderer_->render(f.params, accumulate); };
  if (runner_) runner_(work);
  else work();
  if (auto_skip) {
    const bool before = skip_choice_.preferred(key);
    skip_choice_.report(key, f.params.empty_space_skipping, f.render_ms, pixels_per_step);
    if (skip_choice_.preferred(key) != before)
      spdlog::info("empty-space skipping {} for {}: {:.3g} vs {:.3g} ms per megapixel-step", before ? "off" : "on", key,
                   1e6 * skip_choice_.estimate(key, !before), 1e6 * skip_choice_.estimate(key, before));
  }
  f.accumulated_after = req.moving ? 0 : accumulated + 1;
  if (req.moving) quality_.update(level, f.render_ms);
  // Zero-copy on the CUDA backend (device frame -> GL texture), else read_image + upload: frame_transfer.h.
  f.transfer_ms = transfer_->transfer(*renderer_, presenter, f.params.camera.width, f.params.camera.height);
  return f;
}

bool FrameRenderer::ensure_table(const std::string& key, const Scene& scene, const Volume& volume) {
  if (key == table_key_) return false;
  table_ = build_transfer_table(scene, volume);
  renderer_->set_transfer(table_);
  table_key_ = key;
  return true;
}

const TransferTable& FrameRenderer::table_for(const Scene& scene, const Volume& volume) {
  if (table_key_.empty()) table_ = build_transfer_table(scene, volume);
  return table_;
}

}  // namespace fdvr
