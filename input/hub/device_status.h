// What the HUD shows per device: is it there, what is it, is it healthy.
#pragma once

#include <cstdint>
#include <string>

namespace fdvr {

enum class DeviceState {
  Waiting,       // configured, not (yet) found: plug it in
  Connected,     // open and delivering
  Disconnected,  // was connected, vanished (unplugged, read error); will be reopened when it returns
  Ended,         // a replay that reached the end of its capture
  Failed,        // cannot be used (permissions, bad descriptor); message says why
};
const char* to_string(DeviceState state);

struct DeviceStatus {
  std::string name;     // from the bindings file
  std::string driver;   // spacemouse, shuttle, hid, evdev, gpio-encoder...
  std::string bindings; // the bindings file its entry came from, or "no bindings" (listed, never an error)
  std::string path;     // /dev/hidraw3, /dev/input/event5, gpiochip0:17,18, replay file
  DeviceState state = DeviceState::Waiting;
  std::string message;  // last problem, e.g. "permission denied: see config/udev"
  bool replay = false;
  std::uint32_t connects = 0;        // how often it was (re)connected
  std::uint64_t reports = 0;         // raw reports / frames / edges read
  std::uint64_t ignored_reports = 0; // not understood (short, long, unknown ID, garbage)
  std::uint64_t events = 0;          // normalized events produced
  std::int64_t last_event_ns = 0;
  std::string layer;                 // the bindings layer it is in ("view", "lens"), "" when it has none
};

}  // namespace fdvr
