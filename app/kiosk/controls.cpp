#include "controls.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fdvr {

namespace {

// The vocabulary of config/controls.md. Ranges that depend on the scene (focus distance, pan) are set by
// configure_for_scene; the generic ones here are safe for any volume.
std::vector<ControlSpec> builtin_controls() {
  using K = ControlKind;
  return {
      {"focus_distance", K::Continuous, 1, 1e5, 500, "mm", "thin-lens focus distance L (camera z)"},
      {"aperture", K::Continuous, 0, 100, 0, "mm", "aperture diameter"},
      {"focus_half_range", K::Continuous, 0, 500, 0, "mm", "half width of the in-focus band"},
      {"material.select", K::Index, 0, 0, 0, "", "TF material the blur control acts on"},
      {"material.blur", K::Continuous, 1, 30, 1, "level", "TFBB kernel size of the selected material", false, false},
      {"fbcc.mode", K::Index, 0, 3, 0, "", "none, gradient-red-blue, discrete-red-blue, discrete-yellow-cyan"},
      {"fbcc.strength", K::Continuous, 0.05, 5, 1, "", "chroma coding strength cs in (0, 5]"},
      {"edge.color", K::Index, 0, 2, 0, "", "empty-space colour: neutral, dark, light"},
      {"camera.yaw", K::Continuous, -180, 180, 0, "degrees", "orbit about the head axis", true},
      {"camera.pitch", K::Continuous, -89, 89, 0, "degrees", "orbit elevation"},
      {"camera.roll", K::Continuous, -180, 180, 0, "degrees", "roll about the view axis", true},
      {"camera.pan_x", K::Continuous, -1000, 1000, 0, "mm", "orbit target along the image's x"},
      {"camera.pan_y", K::Continuous, -1000, 1000, 0, "mm", "orbit target along the image's y"},
      {"camera.zoom", K::Continuous, -3, 3, 0, "log2", "dolly: distance = start distance / 2^zoom"},
      {"focus.pick", K::Trigger, 0, 0, 0, "", "focus on the first opacity under the centre/pointer", false, false},
      {"focus.sweep", K::Toggle, 0, 1, 0, "", "oscillate the focus through a band", false, false},
      {"focus.lock", K::Toggle, 0, 1, 0, "", "ignore focus changes until unlocked"},
      // The tilted plane of focus (kernels/focal_plane.h); the limits are kMaxTiltDeg, set again per scene.
      {"focus.tilt_x", K::Continuous, -70, 70, 0, "degrees", "plane of focus tilted about the image's horizontal axis"},
      {"focus.tilt_y", K::Continuous, -70, 70, 0, "degrees", "plane of focus tilted about the image's vertical axis"},
      {"focus.along", K::Trigger, 0, 0, 0, "", "pick a point to follow; the second tilts the plane through both", false,
       false},
      // Rocking (motion parallax, rocking.h): the view swings about the focus point from converged frames.
      {"camera.rock", K::Toggle, 0, 1, 0, "", "rock the view about the focus point", false, false},
      {"camera.rock_amplitude", K::Continuous, 0.5, 15, 3, "degrees", "rocking amplitude (half the swing)"},
      {"camera.rock_period", K::Continuous, 0.5, 20, 2, "s", "rocking period"},
      {"camera.rock_axis", K::Index, 0, 1, 0, "", "rocking axis: vertical (side to side), horizontal (nodding)"},
      {"preset.next", K::Trigger, 0, 0, 0, "", "next TF preset", false, false},
      {"preset.index", K::Index, 0, 0, 0, "", "current TF preset (the scene's own TF is -1)"},
      {"snapshot", K::Trigger, 0, 0, 0, "", "save the rendered image (no HUD)", false, false},
      {"reset", K::Trigger, 0, 0, 0, "", "back to the scene's start values", false, false},
      {"study.yes", K::Trigger, 0, 0, 0, "", "reader study: yes", false, false},
      {"study.no", K::Trigger, 0, 0, 0, "", "reader study: no", false, false},
      {"study.next", K::Trigger, 0, 0, 0, "", "reader study: next case", false, false},
      {"hud.toggle", K::Trigger, 0, 0, 0, "", "show or hide the HUD (kiosk-local)", false, false},
      {"help.toggle", K::Trigger, 0, 0, 0, "", "show or hide the help: keys and what each device's inputs do", false,
       false},
  };
}

bool is_focus_control(const std::string& n) {
  return n == "focus_distance" || n == "focus.pick" || n == "focus.sweep" || n == "focus.tilt_x" || n == "focus.tilt_y" ||
         n == "focus.along";
}

}  // namespace

ControlRegistry::ControlRegistry() : specs_(builtin_controls()) {
  for (size_t i = 0; i < specs_.size(); ++i) index_[specs_[i].name] = i;
  reset_to_defaults();
}

const ControlSpec* ControlRegistry::find(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &specs_[it->second];
}

ControlSpec& ControlRegistry::spec(const std::string& name) {
  auto it = index_.find(name);
  if (it == index_.end()) throw std::out_of_range("unknown control " + name);
  return specs_[it->second];
}

double ControlRegistry::value(const std::string& name) const {
  if (name == "material.blur") {
    const int sel = int(values_.at("material.select"));
    return materials_.empty() ? 1.0 : values_.at("material." + std::to_string(sel) + ".blur");
  }
  auto it = values_.find(name);
  if (it == values_.end()) throw std::out_of_range("unknown control " + name);
  return it->second;
}

void ControlRegistry::set_range(const std::string& name, double lo, double hi, double def) {
  ControlSpec& s = spec(name);
  s.min = lo;
  s.max = std::max(lo, hi);
  s.default_value = std::min(std::max(def, s.min), s.max);
  bool c;
  values_[name] = clamp_or_wrap(s, values_.count(name) ? values_[name] : def, &c);
}

void ControlRegistry::set_materials(const std::vector<std::string>& names, const std::vector<int>& blur, int n_max) {
  for (size_t i = 0; i < materials_.size(); ++i) {  // drop the previous scene's per-material controls
    const std::string n = "material." + std::to_string(i) + ".blur";
    values_.erase(n);
    index_.erase(n);
  }
  specs_.erase(std::remove_if(specs_.begin(), specs_.end(),
                              [](const ControlSpec& s) { return s.name.rfind("material.", 0) == 0 && s.name.size() > 9 &&
                                                                std::isdigit((unsigned char)s.name[9]); }),
               specs_.end());
  materials_ = names;
  for (size_t i = 0; i < names.size(); ++i)
    specs_.push_back({"material." + std::to_string(i) + ".blur", ControlKind::Continuous, 1, double(n_max),
                      double(i < blur.size() ? blur[i] : 1), "level", "TFBB blur of material " + names[i]});
  index_.clear();
  for (size_t i = 0; i < specs_.size(); ++i) index_[specs_[i].name] = i;
  for (size_t i = 0; i < names.size(); ++i) {
    const ControlSpec& s = specs_[index_["material." + std::to_string(i) + ".blur"]];
    values_[s.name] = s.default_value;
  }
  spec("material.blur").max = n_max;
  set_range("material.select", 0, names.empty() ? 0 : double(names.size() - 1), 0);
}

double ControlRegistry::clamp_or_wrap(const ControlSpec& s, double v, bool* clamped) const {
  *clamped = false;
  if (!std::isfinite(v)) {  // a NaN from a broken source must never reach the renderer
    *clamped = true;
    return s.default_value;
  }
  if (s.kind == ControlKind::Index) {
    v = std::round(v);
    const double n = s.max - s.min + 1;
    if (v < s.min || v > s.max) {
      *clamped = true;
      v = s.min + std::fmod(std::fmod(v - s.min, n) + n, n);  // indices cycle
    }
    return v;
  }
  if (s.kind == ControlKind::Toggle) return v != 0 ? 1.0 : 0.0;
  if (s.wraps) {
    const double span = s.max - s.min;
    if (v < s.min || v >= s.max) v = s.min + std::fmod(std::fmod(v - s.min, span) + span, span);
    return v;
  }
  if (v < s.min) *clamped = true, v = s.min;
  if (v > s.max) *clamped = true, v = s.max;
  return v;
}

ControlOutcome ControlRegistry::apply(const ControlEvent& e) {
  ControlOutcome out;
  const ControlSpec* s = find(e.control);
  if (!s) return out;
  out.known = true;
  last_event_ns_ = std::max(last_event_ns_, e.time_ns);
  if (values_.at("focus.lock") != 0 && is_focus_control(e.control)) {
    out.ignored = true;
    return out;
  }
  std::string target = e.control;
  if (e.control == "material.blur") {
    if (materials_.empty()) {
      out.ignored = true;
      return out;
    }
    target = "material." + std::to_string(int(values_.at("material.select"))) + ".blur";
    s = find(target);
  }
  out.control = target;
  if (s->kind == ControlKind::Trigger) {
    if (e.change == ControlChange::Hold && e.value == 0) return out;  // a trigger fires on press only
    out.action = e.control;
    return out;
  }
  const double old = values_.at(target);
  double v = old;
  switch (e.change) {
    case ControlChange::Relative: v = old + e.value; break;
    case ControlChange::Absolute: v = e.value; break;
    case ControlChange::Trigger: v = s->kind == ControlKind::Toggle ? 1.0 - old : old + 1.0; break;
    case ControlChange::Hold: v = s->kind == ControlKind::Toggle ? (e.value != 0 ? 1.0 : 0.0) : old; break;
  }
  v = clamp_or_wrap(*s, v, &out.clamped);
  if (v != old) {
    values_[target] = v;
    out.changed = true;
  }
  return out;
}

bool ControlRegistry::set(const std::string& name, double v) {
  ControlSpec& s = spec(name);
  bool c;
  v = clamp_or_wrap(s, v, &c);
  if (values_[name] == v) return false;
  values_[name] = v;
  return true;
}

void ControlRegistry::reset_to_defaults() {
  for (const ControlSpec& s : specs_)
    if (s.kind != ControlKind::Trigger) values_[s.name] = s.default_value;
}

std::map<std::string, double> ControlRegistry::persisted_values() const {
  std::map<std::string, double> out;
  for (const ControlSpec& s : specs_)
    if (s.persisted && s.kind != ControlKind::Trigger) out[s.name] = values_.at(s.name);
  return out;
}

void ControlRegistry::restore(const std::map<std::string, double>& values) {
  for (const auto& [name, v] : values)
    if (const ControlSpec* s = find(name); s && s->persisted && s->kind != ControlKind::Trigger) set(name, v);
}

std::string format_value(const ControlSpec& s, double v) {
  static const char* fbcc[] = {"none", "gradient-red-blue", "discrete-red-blue", "discrete-yellow-cyan"};
  static const char* edge[] = {"neutral", "dark", "light"};
  static const char* rock_axis[] = {"vertical", "horizontal"};
  if (s.name == "camera.rock_axis" && v >= 0 && v <= 1) return rock_axis[int(v)];
  if (s.name == "fbcc.mode" && v >= 0 && v <= 3) return fbcc[int(v)];
  if (s.name == "edge.color" && v >= 0 && v <= 2) return edge[int(v)];
  if (s.kind == ControlKind::Toggle) return v != 0 ? "on" : "off";
  char buf[64];
  if (s.kind == ControlKind::Index || s.units == "level") std::snprintf(buf, sizeof buf, "%d", int(std::lround(v)));
  else std::snprintf(buf, sizeof buf, "%.1f", v);
  return s.units.empty() || s.units == "level" ? std::string(buf) : std::string(buf) + " " + (s.units == "degrees" ? "deg" : s.units);
}

}  // namespace fdvr
