#include "keyboard_mouse.h"

namespace fdvr {

std::vector<ControlEvent> KeyboardMouse::translate(const UiEvent& e) {
  std::vector<ControlEvent> out;
  auto rel = [&](const char* c, double v) { out.push_back({c, ControlChange::Relative, v, e.time_ns, "keyboard"}); };
  auto trig = [&](const char* c) { out.push_back({c, ControlChange::Trigger, 0, e.time_ns, "keyboard"}); };
  const bool shift = e.mods & keys::ModShift;
  switch (e.type) {
    case UiEvent::CloseRequest: quit_ = true; break;
    case UiEvent::KeyDown:
    case UiEvent::KeyRepeat: {
      const bool repeat = e.type == UiEvent::KeyRepeat;
      switch (e.key) {
        case keys::Left: shift ? rel("camera.pan_x", -10) : rel("camera.yaw", -5); break;
        case keys::Right: shift ? rel("camera.pan_x", 10) : rel("camera.yaw", 5); break;
        case keys::Up: shift ? rel("camera.pan_y", 10) : rel("camera.pitch", 5); break;
        case keys::Down: shift ? rel("camera.pan_y", -10) : rel("camera.pitch", -5); break;
        case keys::PageUp: case keys::Equal: case keys::KpAdd: rel("camera.zoom", 0.1); break;
        case keys::PageDown: case keys::Minus: case keys::KpSubtract: rel("camera.zoom", -0.1); break;
        case 'F': rel("focus_distance", 5); break;
        case 'V': rel("focus_distance", -5); break;
        // 8 mm a press: a visible change of depth blur within a few presses; shift for fine steps.
        case 'A': rel("aperture", shift ? 1 : 8); break;
        case 'Z': rel("aperture", shift ? -1 : -8); break;
        case 'R': rel("focus_half_range", 2); break;
        case 'E': rel("focus_half_range", -2); break;
        case keys::LeftBracket: rel("material.select", -1); break;
        case keys::RightBracket: rel("material.select", 1); break;
        case 'B': rel("material.blur", shift ? 1 : -1); break;  // shift+B: more (N is "no" in a reader study)
        case 'N': rel("material.blur", 1); break;
        case 'X': rel("fbcc.strength", shift ? 0.25 : -0.25); break;
        case 'Q': rel("camera.roll", shift ? -5 : 5); break;
        case 'I': rel("focus.tilt_x", 2); break;   // plane of focus: farther at the top
        case 'K': rel("focus.tilt_x", -2); break;
        case 'U': rel("focus.tilt_y", 2); break;   // farther at the right
        case 'J': rel("focus.tilt_y", -2); break;
        default:
          if (repeat) break;  // the rest are one-shot actions: a held key must not fire them again
          switch (e.key) {
            case 'C': trig("fbcc.mode"); break;
            case 'G': trig("edge.color"); break;
            case 'P': pick_at_pointer_ = false; trig("focus.pick"); break;
            case 'S': trig("focus.sweep"); break;
            case 'O':  // focus along: a point under the pointer (the screen centre before the pointer moved)
              pick_at_pointer_ = pointer_seen_;
              pick_x_ = last_x_;
              pick_y_ = last_y_;
              trig("focus.along");
              break;
            case 'W': trig("camera.rock"); break;
            case 'L': trig("focus.lock"); break;
            case 'T': trig("preset.next"); break;
            case keys::F12: case keys::Enter: trig("snapshot"); break;
            case keys::Backspace: trig("reset"); break;
            case 'H': trig("hud.toggle"); break;
            case keys::F1: case keys::Slash: trig("help.toggle"); break;
            case keys::Escape: quit_ = true; break;
            default: break;
          }
      }
      break;
    }
    case UiEvent::ButtonDown:
      if (e.key == 2) {
        pick_at_pointer_ = true;
        pick_x_ = e.x;
        pick_y_ = e.y;
        out.push_back({"focus.pick", ControlChange::Trigger, 0, e.time_ns, "mouse"});
      } else {
        dragging_[e.key] = true;
      }
      last_x_ = e.x;
      last_y_ = e.y;
      break;
    case UiEvent::ButtonUp:
      if (e.key < 2) dragging_[e.key] = false;
      break;
    case UiEvent::PointerMove: {
      pointer_seen_ = true;
      const double dx = e.x - last_x_, dy = e.y - last_y_;
      last_x_ = e.x;
      last_y_ = e.y;
      if (dragging_[0]) {  // orbit: a quarter degree per pixel
        if (dx) out.push_back({"camera.yaw", ControlChange::Relative, 0.25 * dx, e.time_ns, "mouse"});
        if (dy) out.push_back({"camera.pitch", ControlChange::Relative, 0.25 * dy, e.time_ns, "mouse"});
      } else if (dragging_[1]) {
        if (dx) out.push_back({"camera.pan_x", ControlChange::Relative, -pan_per_px_ * dx, e.time_ns, "mouse"});
        if (dy) out.push_back({"camera.pan_y", ControlChange::Relative, pan_per_px_ * dy, e.time_ns, "mouse"});
      }
      break;
    }
    case UiEvent::Scroll:
      if (e.y) out.push_back({"camera.zoom", ControlChange::Relative, 0.1 * e.y, e.time_ns, "mouse"});
      break;
    case UiEvent::KeyUp:
    case UiEvent::Text: break;  // typed text is for a mode's text field (the study author's questions)
  }
  return out;
}

}  // namespace fdvr
