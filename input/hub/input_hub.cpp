#include "input/hub/input_hub.h"

#include <deque>

#include "input/bindings/bindings_file.h"
#include "input/hub/coalesce.h"
#include "input/hub/hub_core.h"
#include "input/hub/live_interface.h"
#include "platform/error.h"

namespace fdvr {

InputHub::InputHub(InputHubOptions options)
    : options_(std::move(options)), core_(std::make_unique<HubCore>(options_.queue_capacity)) {}

InputHub::~InputHub() { stop_live(); }

void InputHub::stop_live() { live_.reset(); }

const BindingsConfig& InputHub::snapshot() {
  // Device instances keep pointers into their configuration; a snapshot per use keeps those valid
  // whatever load_bindings does later.
  snapshots_.push_back(std::make_unique<BindingsConfig>(config_));
  return *snapshots_.back();
}

void InputHub::load_bindings_text(const std::string& text, const std::string& origin) {
  BindingsConfig more = parse_bindings(text, origin);
  for (DeviceConfig& d : more.devices) config_.devices.push_back(std::move(d));
}

void InputHub::load_bindings(const std::string& path) {
  BindingsConfig more = load_bindings_file(path);
  for (DeviceConfig& d : more.devices) config_.devices.push_back(std::move(d));
}

void InputHub::add_replay(const std::string& path, ReplayOptions options, bool list_unbound) {
  if (list_unbound) options.unbound = &unbound_;
  auto sources = open_replay(path, snapshot(), *core_, options);
  for (auto& s : sources) {
    replays_.push_back(std::move(s));
    replay_done_.push_back(false);
  }
}

bool InputHub::replays_finished() const {
  for (bool done : replay_done_)
    if (!done) return false;
  return true;
}

std::uint32_t InputHub::add_virtual_device(const std::string& device_name) {
  for (const DeviceConfig& d : config_.devices)
    if (d.name == device_name) {
      const BindingsConfig& snap = snapshot();
      const DeviceConfig& kept = snap.devices[std::size_t(&d - config_.devices.data())];
      std::uint32_t id = core_->add_source(kept, "virtual", false);
      core_->set_state(id, DeviceState::Connected, "virtual device", 0);
      return id;
    }
  throw InputError("no device named '" + device_name + "' in the loaded bindings");
}

void InputHub::push(std::uint32_t source, std::vector<DeviceEvent> events) { core_->push(source, events); }

std::vector<ControlEvent> InputHub::poll(std::int64_t now_ns) {
  for (std::size_t i = 0; i < replays_.size(); ++i)
    if (!replay_done_[i]) replay_done_[i] = !replays_[i]->pump(now_ns);

  std::vector<QueueItem> items;
  core_->drain(items);
  std::vector<ControlEvent> out;
  std::vector<DeviceStatus> status;
  if (tap_) status = core_->status();
  for (const QueueItem& item : items) {
    BindingEngine* engine = core_->engine(item.event.source);
    if (!engine) continue;
    switch (item.type) {
      case QueueItem::Type::Disconnected: engine->release_all(item.event.time_ns, out); break;
      case QueueItem::Type::Connected: break;
      case QueueItem::Type::Input:
        if (tap_ && item.event.source < status.size()) tap_(status[item.event.source], item.event);
        engine->on_event(item.event, out);
        break;
    }
  }
  for (std::uint32_t id = 0; id < core_->source_count(); ++id)
    if (BindingEngine* engine = core_->engine(id)) engine->advance(now_ns, out);
  return coalesce_control_events(std::move(out), dropped_triggers_);
}

std::vector<DeviceStatus> InputHub::device_status() const { return core_->status(); }

InputHubCounters InputHub::counters() const {
  InputHubCounters c;
  c.queue = core_->queue_counters();
  c.dropped_triggers = dropped_triggers_;
  for (std::uint32_t id = 0; id < core_->source_count(); ++id)
    if (BindingEngine* engine = core_->engine(id)) {
      c.unbound_events += engine->unbound_events();
      c.mismatched_events += engine->mismatched_events();
    }
  return c;
}

}  // namespace fdvr
