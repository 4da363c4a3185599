#include "input/evdev/evdev_decoder.h"

#include <algorithm>

namespace fdvr {
namespace {

const char* rel_name(std::uint16_t c) {
  static const char* names[] = {"x", "y", "z", "rx", "ry", "rz", "hwheel", "dial", "wheel", "misc"};
  return c < 10 ? names[c] : nullptr;
}
const char* abs_name(std::uint16_t c) {
  static const char* names[] = {"x", "y", "z", "rx", "ry", "rz", "throttle", "rudder", "wheel", "gas", "brake"};
  if (c < 11) return names[c];
  if (c == 0x10) return "hat0x";
  if (c == 0x11) return "hat0y";
  return nullptr;
}
std::string key_name(std::uint16_t c) {
  // Letters are laid out like a QWERTY keyboard in the kernel's numbering.
  static const char* q = "qwertyuiop";   // 16..25
  static const char* a = "asdfghjkl";    // 30..38
  static const char* z = "zxcvbnm";      // 44..50
  if (c >= 16 && c <= 25) return std::string(1, q[c - 16]);
  if (c >= 30 && c <= 38) return std::string(1, a[c - 30]);
  if (c >= 44 && c <= 50) return std::string(1, z[c - 44]);
  if (c >= 2 && c <= 10) return std::string(1, char('1' + c - 2));
  if (c == 11) return "0";
  if (c >= 59 && c <= 68) return "f" + std::to_string(c - 58);
  if (c >= 0x100 && c <= 0x109) return std::to_string(c - 0x100);  // BTN_0..BTN_9 (prefix "btn.")
  switch (c) {
    case 1: return "esc";
    case 14: return "backspace";
    case 15: return "tab";
    case 28: return "enter";
    case 29: return "leftctrl";
    case 42: return "leftshift";
    case 56: return "leftalt";
    case 57: return "space";
    case 87: return "f11";
    case 88: return "f12";
    case 103: return "up";
    case 104: return "pageup";
    case 105: return "left";
    case 106: return "right";
    case 108: return "down";
    case 109: return "pagedown";
    case 113: return "mute";
    case 114: return "volumedown";
    case 115: return "volumeup";
    case 163: return "nextsong";
    case 164: return "playpause";
    case 165: return "previoussong";
    case 0x110: return "left";
    case 0x111: return "right";
    case 0x112: return "middle";
    default: return std::to_string(c);
  }
}

}  // namespace

std::string evdev_input_name(std::uint16_t type, std::uint16_t code) {
  switch (type) {
    case ev::kRel:
      if (const char* n = rel_name(code)) return std::string("rel.") + n;
      return "rel." + std::to_string(code);
    case ev::kAbs:
      if (const char* n = abs_name(code)) return std::string("abs.") + n;
      return "abs." + std::to_string(code);
    case ev::kKey:
      return (code >= 0x100 ? "btn." : "key.") + key_name(code);
    default:
      return "ev" + std::to_string(type) + "." + std::to_string(code);
  }
}

void EvdevDecoder::feed(const EvdevEvent& e, std::vector<DeviceEvent>& out) {
  switch (e.type) {
    case ev::kSyn:
      if (e.code == ev::kSynReport) {
        ++counters_.reports;
        for (DeviceEvent& d : pending_) out.push_back(std::move(d));
        pending_.clear();
      } else if (e.code == ev::kSynDropped) {
        // The kernel buffer overflowed: the frame in progress is incomplete. libevdev resyncs the state
        // for live devices; here the partial frame is dropped and counted.
        ++counters_.ignored;
        counters_.last_problem = "SYN_DROPPED: kernel event buffer overflow";
        pending_.clear();
      }
      return;
    case ev::kRel:
      if (e.value == 0) return;  // the kernel never sends these; a capture might
      pending_.push_back({0, evdev_input_name(e.type, e.code), InputKind::Relative, double(e.value), 0, 0, e.time_ns});
      return;
    case ev::kAbs: {
      auto it = abs_.find(e.code);
      EvdevAbsRange r = it == abs_.end() ? EvdevAbsRange{std::min(e.value, 0), std::max(e.value, 1)} : it->second;
      pending_.push_back({0, evdev_input_name(e.type, e.code), InputKind::Absolute, double(e.value), double(r.min),
                          double(r.max), e.time_ns});
      return;
    }
    case ev::kKey:
      if (e.value == 2) return;  // autorepeat: a held foot switch is one press
      pending_.push_back({0, evdev_input_name(e.type, e.code), InputKind::Button, e.value ? 1.0 : 0.0, 0, 1, e.time_ns});
      return;
    default:
      return;  // EV_MSC scan codes, LED echoes: nothing to report
  }
}

std::int32_t powermate_led_value(int brightness, int pulse_speed, int pulse_table, bool pulse_asleep, bool pulse_awake) {
  brightness = std::clamp(brightness, 0, 255);
  pulse_speed = std::clamp(pulse_speed, 0, 510);
  pulse_table = std::clamp(pulse_table, 0, 2);
  return brightness | pulse_speed << 8 | pulse_table << 17 | int(pulse_asleep) << 19 | int(pulse_awake) << 20;
}

}  // namespace fdvr
