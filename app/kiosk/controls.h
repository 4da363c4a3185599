// The control registry: the one place where the kiosk's named controls live (config/controls.md), with their
// ranges, units and defaults, and their current values. Every input source (keyboard, mouse, the input hub's
// hardware, scripted replay) hands it timestamped ControlEvents; it clamps, wraps and toggles, and tells the
// caller what changed. The view (view_state.h) turns the values into a Scene.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "input/control_event.h"

namespace fdvr {

enum class ControlKind {
  Continuous,  // a number in [min, max], clamped (or wrapped when `wraps`)
  Index,       // an integer choice in [min, max]; relative steps and triggers (cycle) wrap
  Toggle,      // 0/1: a trigger flips it, a hold sets it while held, absolute sets it
  Trigger,     // a one-shot action; no value
};

struct ControlSpec {
  std::string name;
  ControlKind kind = ControlKind::Continuous;
  double min = 0, max = 1, default_value = 0;
  std::string units;  // "mm", "degrees", "log2", "level", "" for dimensionless
  std::string help;
  bool wraps = false;     // continuous controls: angles wrap around instead of clamping
  bool persisted = true;  // part of the view restored after a restart (state file)
};

// What applying one event did.
struct ControlOutcome {
  bool known = false;     // the control name exists
  bool changed = false;   // a value changed (the view must be re-rendered)
  bool clamped = false;   // the request was beyond the range
  bool ignored = false;   // refused, e.g. focus changes while the focus is locked
  std::string action;     // a trigger to act on: "focus.pick", "snapshot", "reset", "preset.next", ...
  std::string control;    // the control that changed (material.blur resolves to material.<i>.blur)
};

class ControlRegistry {
 public:
  // The built-in controls with generic ranges; configure_for_scene() narrows them to the scene.
  ControlRegistry();

  const std::vector<ControlSpec>& specs() const { return specs_; }
  const ControlSpec* find(const std::string& name) const;
  double value(const std::string& name) const;  // throws std::out_of_range for unknown names
  bool has(const std::string& name) const { return find(name) != nullptr; }

  // Changes a control's range and default (and clamps its value into the new range).
  void set_range(const std::string& name, double min, double max, double default_value);
  // Adds the per-material blur controls material.<i>.blur (levels 1..n_max, defaults from the scene).
  void set_materials(const std::vector<std::string>& names, const std::vector<int>& blur, int n_max);
  const std::vector<std::string>& material_names() const { return materials_; }

  ControlOutcome apply(const ControlEvent& event);
  // Sets a value directly (clamped like an absolute event) without a focus-lock check: the focus sweep.
  bool set(const std::string& name, double value);
  void reset_to_defaults();

  // Persisted values, for the state file; restore() ignores unknown names and clamps the rest.
  std::map<std::string, double> persisted_values() const;
  void restore(const std::map<std::string, double>& values);

  std::int64_t last_event_ns() const { return last_event_ns_; }

 private:
  ControlSpec& spec(const std::string& name);
  double clamp_or_wrap(const ControlSpec& s, double v, bool* clamped) const;
  std::vector<ControlSpec> specs_;
  std::map<std::string, size_t> index_;
  std::map<std::string, double> values_;
  std::vector<std::string> materials_;
  std::int64_t last_event_ns_ = 0;
};

std::string format_value(const ControlSpec& spec, double value);  // "512.0 mm", "on", "gradient-red-blue"

}  // namespace fdvr
