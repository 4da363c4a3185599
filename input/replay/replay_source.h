// Feeds a capture file back through the same decoders and bindings a live device uses. Time is mapped so
// the capture's first event happens at the first poll after add_replay (times `speed`): a replay of a
// 10 s capture runs 10 s of kiosk time, and rate-controlled inputs integrate exactly as they did live.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/hub/hub_core.h"

namespace fdvr {

struct ReplayOptions {
  double speed = 1.0;  // > 1 plays faster
  // Where a recorded device that no entry matches gets a placeholder entry (listed as "no bindings", its
  // events unused) instead of an InputError; null: such a capture is refused.
  std::deque<DeviceConfig>* unbound = nullptr;
};

class ReplaySource {
 public:
  virtual ~ReplaySource() = default;
  // Processes every record due by `now_ns` (hub clock); false once the capture is exhausted.
  virtual bool pump(std::int64_t now_ns) = 0;
};

// Reads `path`, detects its format and binds each recorded device to its entry in `config` (throws
// InputError when the file is malformed or no entry matches the recorded device).
std::vector<std::unique_ptr<ReplaySource>> open_replay(const std::string& path, const BindingsConfig& config,
                                                       HubCore& hub, ReplayOptions options = {});

}  // namespace fdvr
