// The view model: the control values (ControlRegistry), the view they move (KioskView), the focus sweep, and
// how far the current view has refined. Control events come in; a FrameRequest (the scene to render, and
// whether it is moving or refining) goes out. Every change of the view goes through mark_changed, the one
// place that restarts refinement and tells the state saver.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "app/scene/scene.h"
#include "controls.h"
#include "focus_tools.h"
#include "kernels/volume.h"
#include "state_file.h"
#include "view_state.h"

namespace fdvr {

struct FrameRequest {
  Scene scene;             // the view at the frame's (adaptive) size
  std::string table_key;   // changes when the TF must be re-baked (preset, a material's blur)
  bool moving = false;     // adaptive quality, no accumulation
  int accumulated = 0;     // frames already accumulated for this still view
  long frame_index = 0;    // frames presented so far (moving frames' random sequence)
};

class ViewModel {
 public:
  // A new scene (start, SIGHUP with another scene, a mode's next scene): the view and every control start
  // from the scene. `focus_point`: make the start focus that patient point's depth (the first-run scene).
  void load(const Scene& scene, const Volume& volume, int width, int height, const Vec3* focus_point);

  ControlRegistry& controls() { return controls_; }
  const ControlRegistry& controls() const { return controls_; }
  const KioskView& view() const { return *view_; }
  bool loaded() const { return view_ != nullptr; }

  // The one "the view changed" step: refinement starts again, the moving state lasts settle time from `t_ns`,
  // and the state file is due.
  void mark_changed(std::int64_t t_ns);
  // The image must be rendered again from scratch, as a still view (a new scene, a reloaded config).
  void restart_still(std::int64_t now_ns, double settle_ms);
  void restart_refinement() { accumulated_ = 0, converged_ = false; }
  // A control event or action produced something the screen must show (control-to-present latency).
  void note_unpresented(std::int64_t t_ns) {
    if (oldest_unpresented_ns_ == 0) oldest_unpresented_ns_ = t_ns;
  }
  std::int64_t take_unpresented() {
    const std::int64_t t = oldest_unpresented_ns_;
    oldest_unpresented_ns_ = 0;
    return t;
  }

  // Actions of the registry that change the view itself.
  void reset();          // "reset": every control back to the scene's start
  void next_preset();    // "preset.next": the next preset this volume can take, its materials' blur controls

  // Focus sweep, started and stopped by the focus.sweep toggle; `depth` is the view's depth range now.
  void sweep_toggled(bool was_sweeping, const DepthRange& depth, double band_mm, double rate_hz, std::int64_t t_ns);
  void advance_sweep(std::int64_t now_ns);
  bool sweeping() const { return sweep_.running(); }

  bool moving(std::int64_t now_ns, double settle_ms) const;
  FrameRequest request(int width, int height, bool moving, long frame_index) const;
  // After the renderer took the request: how many frames the still view now has, and whether that is enough.
  void frame_rendered(bool moving, int accumulated_after, int refine_frames);
  int accumulated() const { return accumulated_; }
  bool converged() const { return converged_; }

  void set_saver(StateSaver* saver) { saver_ = saver; }
  SavedState saved_state() const { return {view_->base().origin, controls_.persisted_values()}; }

 private:
  ControlRegistry controls_;
  std::unique_ptr<KioskView> view_;
  FocusSweep sweep_;
  StateSaver* saver_ = nullptr;
  std::int64_t last_change_ns_ = 0, oldest_unpresented_ns_ = 0;
  int accumulated_ = 0;
  bool converged_ = false;
};

}  // namespace fdvr
