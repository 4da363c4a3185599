#include "frame_renderer.h"

#include "app/scene/scene_build.h"

namespace fdvr {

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
  auto work = [&] { f.render_ms = renderer_->render(f.params, accumulate); };
  if (runner_) runner_(work);
  else work();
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
