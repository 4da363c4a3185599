// A GPIO "device" from the bindings file: a quadrature encoder on two lines (Relative input "rotate") or
// a push button / foot switch on one line (Button input "press"). This part turns line edges into
// DeviceEvents; input/live/gpiod_device.cpp requests the lines through libgpiod and feeds it, and the
// GPIO edge-log replay feeds it from a capture.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "input/device_event.h"
#include "input/gpio/debouncer.h"
#include "input/gpio/quadrature.h"

namespace fdvr {

// A line named by chip and offset, or by line name (then `offset` is -1). The chip is anything
// gpiod_chip_open_lookup() accepts: "gpiochip0", "/dev/gpiochip0", "0" or a label like "tegra234-gpio".
struct GpioLineRef {
  std::string chip;
  int offset = -1;
  std::string name;
  std::string describe() const { return chip + ":" + (offset >= 0 ? std::to_string(offset) : name); }
};

struct GpioConfig {
  bool encoder = true;            // false: a button / foot switch on `lines[0]`
  std::vector<GpioLineRef> lines; // encoder: A, B; button: the switch
  bool active_low = true;         // buttons: pressed pulls the line low (switch to ground with a pull-up)
  std::string bias = "as-is";     // as-is | disable | pull-up | pull-down (needs kernel >= 5.5 and driver support)
  std::int64_t debounce_ns = 10'000'000;
  QuadratureOptions quadrature;
};

class GpioDeviceDecoder {
 public:
  // `initial` holds the line levels read when the lines were requested (or the capture's first levels).
  GpioDeviceDecoder(const GpioConfig& config, std::vector<int> initial);

  void edge(int line_index, int level, std::int64_t time_ns, std::vector<DeviceEvent>& out);
  void advance(std::int64_t now_ns, std::vector<DeviceEvent>& out);  // closes debounce hold-offs
  std::uint64_t invalid_transitions() const { return quadrature_.invalid_transitions(); }
  std::uint64_t suppressed_edges() const { return debouncer_.suppressed_edges(); }

 private:
  void emit_button(const std::vector<DebouncedChange>& changes, std::vector<DeviceEvent>& out);
  GpioConfig config_;
  QuadratureDecoder quadrature_;
  Debouncer debouncer_;
};

}  // namespace fdvr
