// The normalized event every device decoder produces: what a physical input did, with no idea of what it
// controls. Bindings (input/bindings) turn these into fdvr::ControlEvent. Nothing above input/ sees them.
#pragma once

#include <cstdint>
#include <string>

namespace fdvr {

enum class InputKind {
  Relative,  // `value` steps/detents/counts since the previous event (a jog wheel, an encoder, a dial)
  Absolute,  // `value` is a position within [min, max] (3D mouse cap deflection, shuttle ring, pedal)
  Button,    // `value` 1 = pressed, 0 = released
};

struct DeviceEvent {
  std::uint32_t source = 0;  // which device instance (the hub's index); decoders leave it 0
  std::string input;         // the device's name for the control surface part: "tx", "jog", "button.1"
  InputKind kind = InputKind::Relative;
  double value = 0.0;
  double min = 0.0;          // range of an Absolute input (decoders always fill it)
  double max = 0.0;
  std::int64_t time_ns = 0;  // CLOCK_MONOTONIC (live) or capture time (replay)
};

inline const char* to_string(InputKind kind) {
  switch (kind) {
    case InputKind::Relative: return "rel";
    case InputKind::Absolute: return "abs";
    case InputKind::Button: return "button";
  }
  return "?";
}

}  // namespace fdvr
