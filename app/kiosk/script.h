// Scripted control events (`--script FILE`, the demo mode's path): a text file of timestamped ControlEvents.
//
//   # comment                          blank lines and # comments are ignored
//   WHEN  CONTROL  CHANGE  [VALUE]
//
//   WHEN    "1500": milliseconds after the script starts; "+250": after the previous line's time;
//           "converged": as soon as the view has finished refining after everything before (so a saved frame
//           is the converged image, however fast or slow the machine is).
//   CONTROL a name of config/controls.md (e.g. focus_distance, camera.yaw, snapshot).
//   CHANGE  set (absolute) | add (relative) | trigger | hold (VALUE 1 pressed, 0 released).
//   VALUE   a number in the control's units; required for set/add/hold, absent for trigger.
//
// Times are kept in order: a time earlier than the previous line's is an error (so are unknown controls and
// changes, missing or extra values), reported as InputError "FILE:LINE: ...".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "input/control_event.h"

namespace fdvr {

struct ScriptLine {
  std::int64_t time_ms = 0;  // since the script start (for "converged" lines: the previous line's time)
  bool after_converged = false;
  ControlEvent event;        // time_ns is filled in when the event is played
  int line = 0;
};

struct Script {
  std::string origin;
  std::vector<ScriptLine> lines;
};

// `known_control` (optional) validates control names.
Script parse_script(const std::string& text, const std::string& origin,
                    const std::function<bool(const std::string&)>& known_control = {});
Script load_script(const std::string& path, const std::function<bool(const std::string&)>& known_control = {});

// Plays a script against the kiosk's clock.
class ScriptPlayer {
 public:
  ScriptPlayer() = default;
  ScriptPlayer(Script script, std::int64_t start_ns) : script_(std::move(script)), start_ns_(start_ns) {}

  // Events due at `now_ns`; `converged` says whether the view has finished refining. A "converged" line
  // waits until then; after it, later lines' times count from the moment it played.
  std::vector<ControlEvent> poll(std::int64_t now_ns, bool converged);
  bool finished() const { return next_ >= script_.lines.size(); }
  bool active() const { return !script_.lines.empty(); }
  // How long until the next timed event (for the idle wait), or -1 for none / waiting on convergence.
  std::int64_t ns_until_next(std::int64_t now_ns) const;
  void restart(std::int64_t start_ns) {
    next_ = 0;
    start_ns_ = start_ns;
    shift_ns_ = 0;
  }

 private:
  Script script_;
  std::int64_t start_ns_ = 0, shift_ns_ = 0;
  size_t next_ = 0;
};

}  // namespace fdvr
