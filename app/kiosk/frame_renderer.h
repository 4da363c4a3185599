// The frame renderer: from a FrameRequest to an image in the presenter's texture. It owns the Renderer, the
// transfer-table cache (re-baked only when the request's table key changes), adaptive quality (the internal
// resolution and step while the view moves), the "auto" empty-space skipping choice (skip_choice.h) and the frame
// transfer (zero-copy or upload, frame_transfer.h).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "adaptive_quality.h"
#include "frame_transfer.h"
#include "skip_choice.h"
#include "kernels/renderer.h"
#include "kernels/transfer_function.h"
#include "kernels/volume.h"
#include "view_model.h"

namespace fdvr {

class GlPresenter;

struct RenderedFrame {
  RenderParams params;      // what was rendered (camera size = image size)
  double render_ms = 0;     // the backend's own timing
  double transfer_ms = 0;   // into the presenter's texture
  int accumulated_after = 0;  // frames the still view has now (0 while moving)
};

class FrameRenderer {
 public:
  // `backend`: "cpu" or "cuda" (resolved). Created before the display opens (the backend is logged with it).
  FrameRenderer(const std::string& backend, double target_ms, float min_scale, float max_step_factor);
  // Once the display's GL context exists: how frames reach the presenter (throws like FrameTransfer).
  void start_present(PresentMode present) { transfer_ = std::make_unique<FrameTransfer>(present, *renderer_); }
  bool presenting() const { return transfer_ != nullptr; }

  // The renderer's own work (no GL) runs inside `runner`: the kiosk's input pump, which meanwhile reads and
  // stamps input on this thread (input_pump.h). Unset: called directly.
  using Runner = std::function<void(const std::function<void()>& work)>;
  void set_runner(Runner runner) { runner_ = std::move(runner); }
  void set_volume(const Volume& volume);
  void set_target_ms(double ms) { quality_.set_target_ms(ms); }
  // The internal resolution and step for the next frame (full quality when still).
  QualityLevel level(bool moving) const { return moving ? quality_.level() : QualityLevel{}; }
  RenderedFrame render(const FrameRequest& request, const QualityLevel& level, const Volume& volume,
                       GlPresenter& presenter);
  // The TF table for `key` (FrameRequest::table_key) on the renderer, re-baked when the key changed; true then.
  bool ensure_table(const std::string& key, const Scene& scene, const Volume& volume);
  // The TF table for a pick on the current view: the cached one, built if none was yet.
  const TransferTable& table_for(const Scene& scene, const Volume& volume);

  Renderer& renderer() { return *renderer_; }
  const Renderer& renderer() const { return *renderer_; }
  const Image& host_image() { return transfer_->host_image(*renderer_); }
  std::string describe_present() const { return transfer_->describe(); }

 private:
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<FrameTransfer> transfer_;
  AdaptiveQuality quality_;
  SkipChoice skip_choice_;
  TransferTable table_;
  std::string table_key_;
  Runner runner_;
};

}  // namespace fdvr
