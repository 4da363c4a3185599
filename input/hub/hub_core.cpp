#include "input/hub/hub_core.h"

namespace fdvr {

const char* to_string(DeviceState s) {
  switch (s) {
    case DeviceState::Waiting: return "waiting";
    case DeviceState::Connected: return "connected";
    case DeviceState::Disconnected: return "disconnected";
    case DeviceState::Ended: return "ended";
    case DeviceState::Failed: return "failed";
  }
  return "?";
}

std::uint32_t HubCore::add_source(const DeviceConfig& config, const std::string& path, bool replay) {
  std::lock_guard<std::mutex> lock(mutex_);
  Source s{&config, {}, std::make_unique<BindingEngine>(config, config.name)};
  s.status.name = config.name;
  s.status.driver = to_string(config.driver);
  s.status.bindings = config.file.empty() ? "no bindings" : config.file;
  s.status.path = path;
  s.status.replay = replay;
  sources_.push_back(std::move(s));
  return std::uint32_t(sources_.size() - 1);
}

std::int64_t HubCore::find_source(const DeviceConfig& config, const std::string& path) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < sources_.size(); ++i)
    if (sources_[i].config == &config && sources_[i].status.path == path) return std::int64_t(i);
  return -1;
}

void HubCore::set_state(std::uint32_t id, DeviceState state, const std::string& message, std::int64_t time_ns) {
  bool was_connected, now_connected = state == DeviceState::Connected;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (id >= sources_.size()) return;
    DeviceStatus& st = sources_[id].status;
    was_connected = st.state == DeviceState::Connected;
    st.state = state;
    st.message = message;
    if (now_connected && !was_connected) ++st.connects;
  }
  // The poll thread must see the transition in order with the events (to release held deflections).
  if (was_connected && !now_connected) queue_.push_lifecycle(QueueItem::Type::Disconnected, id, time_ns);
  if (now_connected && !was_connected) queue_.push_lifecycle(QueueItem::Type::Connected, id, time_ns);
}

void HubCore::set_path(std::uint32_t id, const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (id < sources_.size()) sources_[id].status.path = path;
}

void HubCore::push(std::uint32_t id, std::vector<DeviceEvent>& events) {
  if (events.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (id >= sources_.size()) return;
    sources_[id].status.events += events.size();
    sources_[id].status.last_event_ns = events.back().time_ns;
  }
  for (DeviceEvent& e : events) {
    e.source = id;
    queue_.push(e);
  }
  events.clear();
}

void HubCore::set_counters(std::uint32_t id, const DecodeCounters& c) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (id >= sources_.size()) return;
  sources_[id].status.reports = c.reports;
  sources_[id].status.ignored_reports = c.ignored;
  if (c.ignored && sources_[id].status.state == DeviceState::Connected)
    sources_[id].status.message = "last ignored report: " + c.last_problem;
}

void HubCore::add_counters(std::uint32_t id, std::uint64_t reports, std::uint64_t ignored) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (id >= sources_.size()) return;
  sources_[id].status.reports += reports;
  sources_[id].status.ignored_reports += ignored;
}

BindingEngine* HubCore::engine(std::uint32_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  return id < sources_.size() ? sources_[id].engine.get() : nullptr;
}

std::size_t HubCore::source_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sources_.size();
}

std::vector<DeviceStatus> HubCore::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<DeviceStatus> list;
  for (const Source& s : sources_) {
    list.push_back(s.status);
    if (s.engine) list.back().layer = s.engine->layer();
  }
  return list;
}

}  // namespace fdvr
