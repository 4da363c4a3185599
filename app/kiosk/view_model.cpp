#include "view_model.h"

#include <algorithm>

namespace fdvr {

void ViewModel::load(const Scene& scene, const Volume& volume, int width, int height, const Vec3* focus_point) {
  view_ = std::make_unique<KioskView>(scene, volume, width, height);
  if (focus_point) view_->set_focus_point(*focus_point);
  controls_ = ControlRegistry();
  view_->configure(controls_);
}

void ViewModel::mark_changed(std::int64_t t_ns) {
  last_change_ns_ = std::max(last_change_ns_, t_ns);
  accumulated_ = 0;
  converged_ = false;
  if (saver_) saver_->changed(t_ns);
}

void ViewModel::restart_still(std::int64_t now_ns, double settle_ms) {
  accumulated_ = 0;
  converged_ = false;
  last_change_ns_ = now_ns - std::int64_t(settle_ms * 1e6) - 1;  // a still view: full resolution at once
}

void ViewModel::reset() {
  controls_.reset_to_defaults();
  view_->configure(controls_);
  sweep_.stop();
}

void ViewModel::next_preset() {
  const ControlSpec* s = controls_.find("preset.index");
  double next = controls_.value("preset.index") + 1;
  if (next > s->max) next = s->min;
  controls_.set("preset.index", next);
  // The materials change with the preset: new per-material blur controls with the preset's defaults.
  Scene tmp = view_->base();
  tmp.tf = view_->transfer_function(int(next));
  std::vector<std::string> names;
  std::vector<int> blur;
  for (const Material& m : tmp.tf.materials) names.push_back(m.name), blur.push_back(m.blur);
  controls_.set_materials(names, blur, tmp.lens.n_max);
}

void ViewModel::sweep_toggled(bool was_sweeping, const DepthRange& dr, double band_mm, double rate_hz,
                              std::int64_t t_ns) {
  const bool sweeping = controls_.value("focus.sweep") != 0;
  if (sweeping && !was_sweeping) {
    const double band = band_mm > 0 ? band_mm : 0.5 * (dr.far_mm - dr.near_mm);
    sweep_.start(controls_.value("focus_distance"), band, rate_hz, t_ns);
  } else if (!sweeping && was_sweeping) {
    sweep_.stop();
  }
}

void ViewModel::advance_sweep(std::int64_t now_ns) {
  if (!sweep_.running()) return;
  if (controls_.set("focus_distance", sweep_.focus_at(now_ns))) {
    last_change_ns_ = now_ns;
    accumulated_ = 0;
    if (saver_) saver_->changed(now_ns);
  }
}

bool ViewModel::moving(std::int64_t now_ns, double settle_ms) const {
  return sweep_.running() || now_ns - last_change_ns_ < std::int64_t(settle_ms * 1e6);
}

FrameRequest ViewModel::request(int width, int height, bool moving, long frame_index) const {
  FrameRequest r;
  r.scene = view_->scene_for(controls_, width, height);
  // The TF is re-baked only when the preset or a material's blur changed.
  r.table_key = std::to_string(int(controls_.value("preset.index")));
  for (const Material& m : r.scene.tf.materials) r.table_key += "," + std::to_string(m.blur);
  r.moving = moving;
  r.accumulated = accumulated_;
  r.frame_index = frame_index;
  return r;
}

void ViewModel::frame_rendered(bool moving, int accumulated_after, int refine_frames) {
  accumulated_ = accumulated_after;
  converged_ = !moving && accumulated_ >= refine_frames;
}

}  // namespace fdvr
