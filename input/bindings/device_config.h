// What a bindings file says about one device: which driver reads it, how it is recognised, its driver
// options, and how its inputs map onto named controls. Parsed from TOML by input/bindings/bindings_file.h;
// the format is documented in input/README.md and the shipped files in config/bindings/.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "input/gpio/gpio_device.h"
#include "input/hid/generic_hid.h"

namespace fdvr {

enum class DriverKind {
  SpaceMouse,  // 3Dconnexion 3D mice, hidraw
  Shuttle,     // Contour ShuttleXpress / ShuttlePRO, hidraw
  Radial,      // Surface-Dial-style radial controllers, hidraw (descriptor driven, dial in degrees)
  Hid,         // anything else with a hidraw node: the generic descriptor mapper
  Evdev,       // devices the kernel claims (PowerMate) or keyboard-style pedals: libevdev, grabbed
  GpioEncoder, // quadrature encoder on two GPIO lines
  GpioButton,  // push button / foot switch on one GPIO line
};
const char* to_string(DriverKind driver);
inline bool is_hidraw(DriverKind d) {
  return d == DriverKind::SpaceMouse || d == DriverKind::Shuttle || d == DriverKind::Radial || d == DriverKind::Hid;
}
inline bool is_gpio(DriverKind d) { return d == DriverKind::GpioEncoder || d == DriverKind::GpioButton; }

// How a device announces itself (hidraw HIDIOCGRAWINFO / evdev ids / a capture's I: and N: lines).
struct DeviceIdentity {
  std::uint16_t bus = 0, vid = 0, pid = 0;
  std::string name;
  std::string path;  // /dev/hidrawN, /dev/input/eventN, a capture file: for the HUD only
};

struct DeviceMatch {
  std::optional<std::uint16_t> vid, pid;
  std::string name_contains;  // substring of the device name, case sensitive
};

enum class BindMode {
  Relative,  // Relative input -> Relative control change: delta * sensitivity * acceleration gain
  Rate,      // Absolute input (deflection) -> Relative change per second: held, integrated over time
  Absolute,  // Absolute input -> Absolute control value mapped onto `range`
  Trigger,   // Button press -> Trigger
  Hold,      // Button -> Hold 1 while pressed, 0 on release
  Step,      // Button press -> Relative change of `sensitivity`
  Layer,     // Button press -> the device's next binding layer (no control; see DeviceConfig::layers)
};
const char* to_string(BindMode mode);

enum class Curve { Linear, Power };

struct BindingConfig {
  std::string input;    // the device's input name ("rx", "jog", "button.1", "rotate", "btn.0")
  std::string control;  // a name from config/controls.md
  BindMode mode = BindMode::Relative;
  double sensitivity = 1.0;  // units of the control per step (relative), per second at full deflection (rate)
  double deadzone = 0.0;     // fraction of the normalized range treated as zero (rate, absolute)
  Curve curve = Curve::Linear;
  double exponent = 2.0;     // for Curve::Power: |n|^exponent, keeping the sign
  bool invert = false;
  double acceleration = 0.0; // relative: gain = 1 + acceleration * (steps per second), capped at max_gain
  double max_gain = 8.0;
  double range_lo = 0.0, range_hi = 1.0;  // absolute: control values at the input's min and max
  bool dominant = true;      // rate bindings of a dominant_axis device take part in the filter
  std::string layer;         // "" = always active; else only while the device is in this layer
};

struct DeviceConfig {
  std::string name;  // shown on the HUD and used as ControlEvent::source
  DriverKind driver = DriverKind::Hid;
  DeviceMatch match;
  bool grab = true;           // evdev: EVIOCGRAB so keys do not reach the console
  bool led = true;            // switch the device LED on while it is in use (3D mice, PowerMate)
  bool dominant_axis = false; // 3D mice: only the most deflected rate axis passes each sample
  std::vector<std::string> layers;  // named binding layers, e.g. {"view", "lens"}; the device starts in the first
  GenericHidOptions hid;      // driver "hid" / "radial": renames and descriptor overrides
  GpioConfig gpio;            // drivers "gpio-encoder" / "gpio-button"
  std::vector<BindingConfig> bindings;
  std::string origin;         // "file.toml device[2]" for messages
  std::string file;           // the bindings file it came from (HUD, log); empty: a device nobody bound

  // Whether a device that announces itself as `id` is this one (the driver's ID table when no match given).
  bool matches(const DeviceIdentity& id) const;
};

struct BindingsConfig {
  std::vector<DeviceConfig> devices;
};

}  // namespace fdvr
