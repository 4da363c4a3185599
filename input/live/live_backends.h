// The thin device back ends: find devices of one kind and read one device until it vanishes or `stop`
// is set. Each reader runs in its own thread, decodes in that thread, and reports through HubCore.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <cstdint>
#include <string>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/hub/hub_core.h"

namespace fdvr {

struct FoundDevice {
  DeviceIdentity identity;  // identity.path is the node to open
};

std::vector<FoundDevice> enumerate_hidraw();
std::vector<FoundDevice> enumerate_evdev();

// Each returns when the device is gone (state Disconnected), cannot be opened (Failed, with the reason),
// or `stop` became true.
void run_hidraw_reader(const DeviceConfig& config, const DeviceIdentity& id, std::uint32_t source, HubCore& hub,
                       const std::atomic<bool>& stop, const std::string& record_path);
void run_evdev_reader(const DeviceConfig& config, const DeviceIdentity& id, std::uint32_t source, HubCore& hub,
                      const std::atomic<bool>& stop);
void run_gpio_reader(const DeviceConfig& config, std::uint32_t source, HubCore& hub, const std::atomic<bool>& stop);

// libusb hotplug: calls `on_change` (from its own thread) when a USB device arrives or leaves. Returns
// an object whose destruction stops it; null when libusb has no hotplug support here (then rescan).
class UsbHotplug {
 public:
  virtual ~UsbHotplug() = default;
};
std::unique_ptr<UsbHotplug> start_usb_hotplug(std::function<void()> on_change, std::string& why_not);

}  // namespace fdvr
