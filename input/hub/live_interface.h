// What InputHub needs from the live back ends (input/live/), so the hub itself links without hidapi,
// libevdev, libgpiod or libusb. Stopping joins every reader and the hotplug thread.
#pragma once

namespace fdvr {

class LiveDevices {
 public:
  virtual ~LiveDevices() = default;  // stops and joins every thread
};

}  // namespace fdvr
