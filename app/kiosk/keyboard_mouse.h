// Keyboard and mouse as a control source: UiEvents from the display become timestamped ControlEvents,
// exactly like the hardware's. The bindings (README "Keys"):
//   arrows: orbit (yaw/pitch)        shift+arrows: pan          PageUp/PageDown, +/-, wheel: zoom
//   F / V: focus +/- 5 mm            A / Z: aperture +/- 8 mm (shift: 1 mm)   R / E: in-focus half range +/- 2 mm
//   [ / ]: select material           B / N (or shift+B): its blur -/+ 1      C: FBCC mode   X / shift+X: strength -/+
//   G: edge colour   P: pick-to-focus (screen centre)   middle click: pick under the pointer
//   S: focus sweep   L: focus lock   T: next preset     F12 or Enter: snapshot   Backspace: reset
//   Q: roll +5 deg (shift: -5)       H: HUD             F1 or ?: key help      Escape: quit (window)
//   left drag: orbit, right drag: pan
#pragma once

#include <utility>
#include <vector>

#include "input/control_event.h"
#include "platform/display/display.h"

namespace fdvr {

class KeyboardMouse {
 public:
  // `units_per_pixel_mm`: pan per dragged pixel (scaled to the volume).
  explicit KeyboardMouse(double pan_mm_per_pixel = 0.5) : pan_per_px_(pan_mm_per_pixel) {}
  std::vector<ControlEvent> translate(const UiEvent& e);
  bool quit_requested() const { return quit_; }
  // Where the last pick-under-pointer asked for (framebuffer pixels); valid after a focus.pick it produced.
  double pick_x() const { return pick_x_; }
  double pick_y() const { return pick_y_; }
  bool pick_at_pointer() const { return pick_at_pointer_; }
  void clear_pick() { pick_at_pointer_ = false; }
  void set_pan_scale(double mm_per_pixel) { pan_per_px_ = mm_per_pixel; }

 private:
  double pan_per_px_;
  bool dragging_[2] = {false, false};
  double last_x_ = 0, last_y_ = 0, pick_x_ = 0, pick_y_ = 0;
  bool pick_at_pointer_ = false, quit_ = false, pointer_seen_ = false;
};

}  // namespace fdvr
