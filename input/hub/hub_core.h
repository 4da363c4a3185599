// The hub's shared state: the configured devices, one record per device instance (live or replay) with
// its status, and the bounded event queue. Device back ends (any thread) report through it; InputHub's
// poll (the kiosk thread) drains it. Internal to input/.
#pragma once

#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "input/bindings/binding_engine.h"
#include "input/bindings/device_config.h"
#include "input/hid/hid_decoder.h"
#include "input/hub/device_status.h"
#include "input/hub/event_queue.h"

namespace fdvr {

class HubCore {
 public:
  explicit HubCore(std::size_t queue_capacity) : queue_(queue_capacity) {}

  // Registers a device instance for `config` (which must outlive the hub); returns its source id.
  std::uint32_t add_source(const DeviceConfig& config, const std::string& path, bool replay);
  // Finds the instance of `config` at `path` (for reconnects), or returns -1.
  std::int64_t find_source(const DeviceConfig& config, const std::string& path) const;

  // Back-end side, thread-safe.
  void set_state(std::uint32_t source, DeviceState state, const std::string& message, std::int64_t time_ns);
  void set_path(std::uint32_t source, const std::string& path);
  void push(std::uint32_t source, std::vector<DeviceEvent>& events);
  void set_counters(std::uint32_t source, const DecodeCounters& counters);
  void add_counters(std::uint32_t source, std::uint64_t reports, std::uint64_t ignored);

  // Poll side.
  void drain(std::vector<QueueItem>& out) { queue_.drain(out); }
  BindingEngine* engine(std::uint32_t source);
  std::size_t source_count() const;

  std::vector<DeviceStatus> status() const;
  QueueCounters queue_counters() const { return queue_.counters(); }

 private:
  struct Source {
    const DeviceConfig* config;
    DeviceStatus status;
    std::unique_ptr<BindingEngine> engine;
  };
  mutable std::mutex mutex_;
  std::deque<Source> sources_;  // deque: stable addresses while sources are added
  EventQueue queue_;
};

}  // namespace fdvr
