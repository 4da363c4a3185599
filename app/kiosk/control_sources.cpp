#include <spdlog/spdlog.h>

#include "control_source.h"

namespace fdvr {

void KeyboardMouseSource::poll(std::int64_t, bool, std::vector<SourcedEvent>& out) {
  for (const UiEvent& u : pump_ ? pump_->take(display_) : display_.poll_events()) {
    if (intercept_ && intercept_(u)) {
      if (on_consumed_) on_consumed_(u.time_ns);
      continue;
    }
    for (const ControlEvent& e : keyboard_.translate(u)) out.push_back({e, true});
  }
}

void KeyboardMouseSource::hud_devices(std::vector<HudDevice>& out) const {
  out.push_back({"keys/mouse", display_.kind() == DisplayKind::Window ? "on" : "n/a"});
}

void ScriptSource::poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) {
  for (const ControlEvent& e : player_.poll(now_ns, converged)) out.push_back({e, false});
}

double ScriptSource::seconds_until_due(std::int64_t now_ns) const {
  const std::int64_t n = player_.ns_until_next(now_ns);
  return n >= 0 ? double(n) * 1e-9 : -1;
}

void ScriptSource::hud_devices(std::vector<HudDevice>& out) const {
  if (player_.active()) out.push_back({"script", player_.finished() ? "ended" : "playing"});
}

void DemoSource::user_input(const ControlEvent& e) {
  last_user_ns_ = e.time_ns;
  if (active_) {
    active_ = false;
    spdlog::info("demo mode ended by {}", e.source);
  }
}

void DemoSource::poll(std::int64_t now_ns, bool converged, std::vector<SourcedEvent>& out) {
  if (!active_ && now_ns - last_user_ns_ > std::int64_t(after_min_ * 60e9)) {
    player_ = ScriptPlayer(script_, now_ns);
    active_ = true;
    spdlog::info("no input for {} min: demo mode", after_min_);
  }
  if (!active_) return;
  if (player_.finished()) player_.restart(now_ns);
  for (const ControlEvent& e : player_.poll(now_ns, converged)) out.push_back({e, false});
}

void DemoSource::hud_devices(std::vector<HudDevice>& out) const {
  if (active_) out.push_back({"demo", "playing (any input stops it)"});
}

}  // namespace fdvr
