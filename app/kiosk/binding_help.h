// What each bound device control does, in words a newcomer reads on the help overlay (F1, or a device's
// help.toggle): "rel.dial: focus distance, 0.5 mm per count, faster when turned fast". Built from the bindings
// file's entries and the control registry's units, so the overlay always says what this kiosk's files say.
#pragma once

#include <string>
#include <vector>

#include "input/bindings/device_config.h"

namespace fdvr {

class ControlRegistry;

struct BindingHelpRow {
  std::string input;  // the device's input name, as the bindings file writes it ("rel.dial", "button.1")
  std::string what;   // what it does, with its amount and units
  bool active = true; // false: bound in a layer the device is not in now
};

// One row per binding of `device`, in file order. `layer` is the device's current binding layer ("" when it
// has none): bindings of another layer say in which mode they act.
std::vector<BindingHelpRow> describe_bindings(const DeviceConfig& device, const ControlRegistry& controls,
                                              const std::string& layer);

// "focus_distance" -> "focus distance", "camera.yaw" -> "camera yaw": the control's name as words.
std::string control_words(const std::string& control);

}  // namespace fdvr
