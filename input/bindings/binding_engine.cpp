#include "input/bindings/binding_engine.h"

#include <algorithm>
#include <cmath>

namespace fdvr {

double shape_value(const BindingConfig& b, double n) {
  double sign = n < 0 ? -1.0 : 1.0;
  double m = std::min(std::fabs(n), 1.0);
  m = m <= b.deadzone ? 0.0 : (m - b.deadzone) / (1.0 - b.deadzone);
  if (b.curve == Curve::Power) m = std::pow(m, b.exponent);
  return b.invert ? -sign * m : sign * m;
}

BindingEngine::BindingEngine(const DeviceConfig& config, std::string source_name)
    : bindings_(config.bindings), state_(config.bindings.size()), dominant_axis_(config.dominant_axis),
      source_(std::move(source_name)), layers_(config.layers) {
  for (std::size_t i = 0; i < bindings_.size(); ++i) by_input_.insert({bindings_[i].input, i});
}

ControlEvent BindingEngine::make(const BindingConfig& b, ControlChange change, double value, std::int64_t t) const {
  ControlEvent e;
  e.control = b.control;
  e.change = change;
  e.value = value;
  e.time_ns = t;
  e.source = source_;
  return e;
}

const std::string& BindingEngine::layer() const {
  static const std::string none;
  return layers_.empty() ? none : layers_[layer_];
}

bool BindingEngine::active(std::size_t i) const {
  return bindings_[i].layer.empty() || (!layers_.empty() && bindings_[i].layer == layers_[layer_]);
}

void BindingEngine::next_layer(std::int64_t now_ns, std::vector<ControlEvent>& out) {
  if (layers_.size() < 2) return;
  advance(now_ns, out);  // what the leaving bindings integrated so far still counts
  const std::size_t next = (layer_ + 1) % layers_.size();
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    if (bindings_[i].layer.empty() || bindings_[i].layer == layers_[next] || !active(i)) continue;
    State& s = state_[i];
    s.held = 0;  // a deflection held while switching must not keep moving the old control
    if (s.pressed && bindings_[i].mode == BindMode::Hold)
      out.push_back(make(bindings_[i], ControlChange::Hold, 0.0, now_ns));
    s.pressed = false;
    s.has_last = false;
  }
  layer_ = next;
  if (dominant_axis_) update_dominant();
}

void BindingEngine::integrate(std::int64_t until_ns) {
  if (!integrated_once_) {
    integrated_once_ = true;
    integrated_until_ = until_ns;
    return;
  }
  std::int64_t dt_ns = std::min(until_ns - integrated_until_, kMaxIntegrationGapNs);
  if (dt_ns <= 0) return;  // out-of-order timestamps: never integrate backwards
  integrated_until_ = until_ns;
  double dt = dt_ns * 1e-9;
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    if (bindings_[i].mode != BindMode::Rate || !active(i)) continue;
    bool passes = !dominant_axis_ || !bindings_[i].dominant || std::int64_t(i) == dominant_;
    if (passes) state_[i].pending += state_[i].held * bindings_[i].sensitivity * dt;
  }
}

void BindingEngine::update_dominant() {
  dominant_ = -1;
  double best = 0;
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    if (bindings_[i].mode != BindMode::Rate || !bindings_[i].dominant || !active(i)) continue;
    double m = std::fabs(state_[i].held);
    if (m > best) { best = m; dominant_ = std::int64_t(i); }
  }
}

void BindingEngine::on_event(const DeviceEvent& e, std::vector<ControlEvent>& out) {
  auto [first, last] = by_input_.equal_range(e.input);
  if (first == last) {
    ++unbound_;
    return;
  }
  // Which bindings act is decided before any of them runs: a layer switch must not let the same press through
  // a binding of the layer it switches to.
  std::vector<std::size_t> acting;
  for (auto it = first; it != last; ++it)
    if (active(it->second)) acting.push_back(it->second);
  for (std::size_t index : acting) {
    const BindingConfig& b = bindings_[index];
    State& s = state_[index];
    switch (b.mode) {
      case BindMode::Relative: {
        double delta = e.value;
        if (e.kind == InputKind::Absolute) {  // a position used as steps: its change
          delta = s.has_last ? e.value - s.last_value : 0.0;
          s.last_value = e.value;
          s.has_last = true;
        } else if (e.kind != InputKind::Relative) { ++mismatched_; break; }
        if (delta == 0) break;
        double gain = 1.0;
        double sign = delta < 0 ? -1.0 : 1.0;
        if (b.acceleration > 0 && s.has_time && sign == s.last_sign) {
          double dt = (e.time_ns - s.last_time) * 1e-9;
          if (dt >= 0 && dt < 0.25) gain = std::min(b.max_gain, 1.0 + b.acceleration * std::fabs(delta) / std::max(dt, 1e-3));
        }
        s.has_time = true;
        s.last_time = e.time_ns;
        s.last_sign = sign;
        double v = delta * b.sensitivity * gain * (b.invert ? -1.0 : 1.0);
        out.push_back(make(b, ControlChange::Relative, v, e.time_ns));
        break;
      }
      case BindMode::Rate: {
        if (e.kind != InputKind::Absolute || e.max <= e.min) { ++mismatched_; break; }
        integrate(e.time_ns);
        double centre = 0.5 * (e.min + e.max), half = 0.5 * (e.max - e.min);
        s.held = shape_value(b, std::clamp((e.value - centre) / half, -1.0, 1.0));
        if (dominant_axis_) update_dominant();
        break;
      }
      case BindMode::Absolute: {
        if (e.kind != InputKind::Absolute || e.max <= e.min) { ++mismatched_; break; }
        double n = shape_value(b, std::clamp((e.value - e.min) / (e.max - e.min), 0.0, 1.0));
        if (n < 0) n += 1.0;  // invert of a [0, 1] value
        double v = b.range_lo + n * (b.range_hi - b.range_lo);
        if (s.has_last && s.last_value == v) break;
        s.has_last = true;
        s.last_value = v;
        out.push_back(make(b, ControlChange::Absolute, v, e.time_ns));
        break;
      }
      case BindMode::Layer: {
        if (e.kind != InputKind::Button) { ++mismatched_; break; }
        const bool pressed = e.value != 0;
        if (pressed == s.pressed) break;
        s.pressed = pressed;
        if (pressed) next_layer(e.time_ns, out);
        break;
      }
      case BindMode::Trigger:
      case BindMode::Hold:
      case BindMode::Step: {
        if (e.kind != InputKind::Button) { ++mismatched_; break; }
        bool pressed = e.value != 0;
        if (pressed == s.pressed) break;
        s.pressed = pressed;
        if (b.mode == BindMode::Hold)
          out.push_back(make(b, ControlChange::Hold, pressed ? 1.0 : 0.0, e.time_ns));
        else if (pressed && b.mode == BindMode::Trigger)
          out.push_back(make(b, ControlChange::Trigger, 0.0, e.time_ns));
        else if (pressed)
          out.push_back(make(b, ControlChange::Relative, b.invert ? -b.sensitivity : b.sensitivity, e.time_ns));
        break;
      }
    }
  }
}

void BindingEngine::advance(std::int64_t now_ns, std::vector<ControlEvent>& out) {
  integrate(now_ns);
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    if (bindings_[i].mode != BindMode::Rate || state_[i].pending == 0) continue;
    out.push_back(make(bindings_[i], ControlChange::Relative, state_[i].pending, now_ns));
    state_[i].pending = 0;
  }
}

void BindingEngine::release_all(std::int64_t now_ns, std::vector<ControlEvent>& out) {
  advance(now_ns, out);
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    State& s = state_[i];
    s.held = 0;
    if (s.pressed && bindings_[i].mode == BindMode::Hold)
      out.push_back(make(bindings_[i], ControlChange::Hold, 0.0, now_ns));
    s.pressed = false;
    s.has_last = false;  // a reconnected absolute device starts afresh
  }
  dominant_ = -1;
}

}  // namespace fdvr
