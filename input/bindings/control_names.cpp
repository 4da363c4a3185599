#include "input/bindings/control_names.h"

#include <algorithm>

namespace fdvr {

const std::vector<std::string>& known_control_names() {
  static const std::vector<std::string> names = {
      "focus_distance", "aperture",     "focus_half_range", "material.select", "material.blur",
      "fbcc.mode",      "fbcc.strength", "edge.color",      "camera.yaw",      "camera.pitch",
      "camera.roll",    "camera.pan_x", "camera.pan_y",     "camera.zoom",     "focus.pick",
      "focus.sweep",    "focus.lock",   "preset.next",      "snapshot",        "reset",
      "study.yes",      "study.no",     "study.next",       "focus.tilt_x",    "focus.tilt_y",
      "focus.along",    "camera.rock",  "camera.rock_amplitude", "camera.rock_period", "camera.rock_axis",
      "browser.move",   "browser.open", "browser.back",     "browser.query",   "hud.toggle",
      "help.toggle",
  };
  return names;
}

bool is_known_control(const std::string& name) {
  const auto& n = known_control_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

}  // namespace fdvr
