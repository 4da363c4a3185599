// The contract between every input source (keyboard, mouse, hardware drivers, scripted replay) and the
// kiosk's controls: a timestamped change to one named control. Nothing above input/ knows devices; nothing
// in input/ knows the renderer. Control names are listed in config/controls.md.
#pragma once

#include <cstdint>
#include <string>

namespace fdvr {

enum class ControlChange {
  Relative,  // add `value` (already scaled by the binding) to the control
  Absolute,  // set the control to `value` (in the control's own units)
  Trigger,   // a one-shot action (snapshot, reset, pick-to-focus); `value` unused
  Hold,      // a momentary state: value 1 while held, 0 on release (e.g. a foot switch)
};

struct ControlEvent {
  std::string control;      // e.g. "focus_distance", "camera.yaw"
  ControlChange change = ControlChange::Relative;
  double value = 0.0;
  std::int64_t time_ns = 0; // CLOCK_MONOTONIC time the source produced it (for latency measurement)
  std::string source;       // device or source name, for the HUD and logs
};

}  // namespace fdvr
