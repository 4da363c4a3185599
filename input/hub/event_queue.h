// The bounded queue between device readers (any thread) and the kiosk's poll (render thread). It never
// grows past `capacity` input events: when full, a new relative event is added into the queued one of
// the same device input (sums are kept exactly), an absolute event replaces the queued one (only the
// latest position matters), and only a button event with nothing to merge into is dropped - and counted.
// Device lifecycle notices (connected / disconnected) are never dropped.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "input/device_event.h"

namespace fdvr {

struct QueueItem {
  enum class Type { Input, Connected, Disconnected } type = Type::Input;
  DeviceEvent event;  // for Connected/Disconnected only source and time_ns are used
};

struct QueueCounters {
  std::uint64_t pushed = 0;      // input events offered
  std::uint64_t merged = 0;      // folded into a queued event because the queue was full
  std::uint64_t dropped = 0;     // lost (button events while full)
  std::size_t high_water = 0;    // most input events queued at once
  std::size_t capacity = 0;
};

class EventQueue {
 public:
  explicit EventQueue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  void push(const DeviceEvent& event);
  void push_lifecycle(QueueItem::Type type, std::uint32_t source, std::int64_t time_ns);
  // Moves everything queued into `out` (appending), in order.
  void drain(std::vector<QueueItem>& out);
  QueueCounters counters() const;

 private:
  static std::string key(const DeviceEvent& e);
  mutable std::mutex mutex_;
  std::deque<QueueItem> items_;
  std::size_t inputs_ = 0;
  std::uint64_t head_seq_ = 0;  // sequence number of items_.front()
  std::unordered_map<std::string, std::uint64_t> latest_;  // key -> sequence number of the latest queued event
  std::size_t capacity_;
  QueueCounters counters_;
};

}  // namespace fdvr
