#include "input/hub/event_queue.h"

namespace fdvr {

std::string EventQueue::key(const DeviceEvent& e) {
  return std::to_string(e.source) + '/' + char('0' + int(e.kind)) + e.input;
}

void EventQueue::push(const DeviceEvent& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counters_.pushed;
  std::string k = key(e);
  if (inputs_ >= capacity_) {
    auto it = latest_.find(k);
    if (it != latest_.end() && it->second >= head_seq_ && e.kind != InputKind::Button) {
      DeviceEvent& queued = items_[it->second - head_seq_].event;
      if (e.kind == InputKind::Relative) queued.value += e.value;
      else queued = e;  // absolute: the latest position wins
      ++counters_.merged;
      return;
    }
    ++counters_.dropped;
    return;
  }
  items_.push_back({QueueItem::Type::Input, e});
  ++inputs_;
  latest_[k] = head_seq_ + items_.size() - 1;
  if (inputs_ > counters_.high_water) counters_.high_water = inputs_;
}

void EventQueue::push_lifecycle(QueueItem::Type type, std::uint32_t source, std::int64_t time_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  QueueItem item;
  item.type = type;
  item.event.source = source;
  item.event.time_ns = time_ns;
  items_.push_back(std::move(item));
}

void EventQueue::drain(std::vector<QueueItem>& out) {
  std::deque<QueueItem> taken;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    taken.swap(items_);
    head_seq_ += taken.size();
    inputs_ = 0;
    latest_.clear();
  }
  for (QueueItem& item : taken) out.push_back(std::move(item));
}

QueueCounters EventQueue::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  QueueCounters c = counters_;
  c.capacity = capacity_;
  return c;
}

}  // namespace fdvr
