// Picks the bindings entry for a device that announced itself, and builds its decoder. Shared by the live
// back ends and the replay, so a capture goes through exactly what the real device would.
#pragma once

#include <memory>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/hid/hid_decoder.h"

namespace fdvr {

enum class DeviceFamily { Hidraw, Evdev, Gpio };

// The first device entry of that family whose match accepts `id` (GPIO: by name), or nullptr.
const DeviceConfig* find_device_config(const BindingsConfig& config, const DeviceIdentity& id, DeviceFamily family);

// Throws InputError when the descriptor does not parse or lacks what the driver needs.
std::unique_ptr<HidDecoder> make_hid_decoder(const DeviceConfig& config, const DeviceIdentity& id,
                                             const std::vector<std::uint8_t>& descriptor);

}  // namespace fdvr
