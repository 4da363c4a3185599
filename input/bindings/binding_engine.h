// Applies one device's bindings: normalized DeviceEvents in, fdvr::ControlEvents out.
//   relative  delta * sensitivity * gain, gain = min(max_gain, 1 + acceleration * steps/s) (libinput-like:
//             a slow turn is precise, a fast spin covers the range; a reversal or a pause > 250 ms starts
//             again at gain 1, so backing off an overshoot is precise); invert flips the sign.
//   rate      the input is a deflection (3D mouse cap, shuttle ring): normalized to [-1, 1] around the
//             centre of its range, deadzone removed and the rest rescaled to [0, 1], curve applied, then
//             HELD until the next event and integrated over time: the control changes by
//             sensitivity * n per second. Gaps longer than 250 ms are clamped (a stalled reader must not
//             cause a jump). With dominant_axis, only the most deflected rate binding passes at a time.
//   absolute  position normalized to [0, 1], deadzone at the low end, curve, invert, mapped onto range.
//   trigger / hold / step   button press -> Trigger, press/release -> Hold 1/0, press -> +sensitivity.
//   layer     button press -> the device's next layer. A binding with a `layer` acts only while the device is
//             in it (a 3D mouse's "view" and "lens" modes: the same tilt orbits or tilts the plane of focus);
//             leaving a layer ends its bindings as an unplug would (deflections zeroed, holds released).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/control_event.h"
#include "input/device_event.h"

namespace fdvr {

// The shaping of a normalized value: deadzone, curve and invert. `n` in [-1, 1] (signed inputs) or
// [0, 1] (absolute mode); the sign is kept.
double shape_value(const BindingConfig& binding, double n);

class BindingEngine {
 public:
  static constexpr std::int64_t kMaxIntegrationGapNs = 250'000'000;

  BindingEngine(const DeviceConfig& config, std::string source_name);

  void on_event(const DeviceEvent& event, std::vector<ControlEvent>& out);
  // Integrates held deflections up to `now_ns` and emits what accumulated.
  void advance(std::int64_t now_ns, std::vector<ControlEvent>& out);
  // The device went away: integrate up to `now_ns`, then zero every deflection and release every hold
  // (a 3D mouse unplugged while deflected must not keep the camera spinning).
  void release_all(std::int64_t now_ns, std::vector<ControlEvent>& out);

  // The layer the device is in ("" when it has none).
  const std::string& layer() const;
  std::uint64_t unbound_events() const { return unbound_; }
  std::uint64_t mismatched_events() const { return mismatched_; }
  const std::string& source_name() const { return source_; }

 private:
  struct State {
    double held = 0;          // rate: shaped deflection in [-1, 1]
    double pending = 0;       // rate: integrated change not yet emitted
    double last_value = 0;    // relative from absolute input / absolute: last emitted
    bool has_last = false;
    std::int64_t last_time = 0;
    bool pressed = false;
    bool has_time = false;    // relative: last_time/last_sign are valid
    double last_sign = 0;
  };
  void integrate(std::int64_t until_ns);
  void update_dominant();
  bool active(std::size_t binding) const;
  void next_layer(std::int64_t now_ns, std::vector<ControlEvent>& out);
  ControlEvent make(const BindingConfig& b, ControlChange change, double value, std::int64_t t) const;

  std::vector<BindingConfig> bindings_;
  std::vector<State> state_;
  std::multimap<std::string, std::size_t> by_input_;
  bool dominant_axis_ = false;
  std::int64_t dominant_ = -1;  // index of the binding that passes, -1 none
  bool integrated_once_ = false;
  std::int64_t integrated_until_ = 0;
  std::string source_;
  std::vector<std::string> layers_;
  std::size_t layer_ = 0;
  std::uint64_t unbound_ = 0, mismatched_ = 0;
};

}  // namespace fdvr
