#include "input/replay/replay_source.h"

#include <cstdio>

#include "input/evdev/evdev_decoder.h"
#include "input/gpio/gpio_device.h"
#include "input/hub/decoder_factory.h"
#include "input/replay/recordings.h"
#include "platform/error.h"

namespace fdvr {
namespace {

std::string id_text(const DeviceIdentity& id) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04x:%04x", id.vid, id.pid);
  return "'" + id.name + "' (" + buf + ")";
}

// Shared clock mapping and record walking; subclasses decode one record kind.
template <typename Record>
class RecordReplay : public ReplaySource {
 public:
  RecordReplay(HubCore& hub, std::uint32_t source, std::vector<Record> records, bool truncated, ReplayOptions options)
      : hub_(hub), source_(source), records_(std::move(records)), truncated_(truncated), options_(options) {}

  bool pump(std::int64_t now_ns) override {
    if (done_) return false;
    if (!started_) {
      started_ = true;
      start_now_ = now_ns;
      start_capture_ = records_.empty() ? 0 : time_of(records_.front());
      hub_.set_state(source_, DeviceState::Connected, "replaying", now_ns);
      reset();
    }
    std::vector<DeviceEvent> events;
    while (next_ < records_.size()) {
      const Record& r = records_[next_];
      std::int64_t t = start_now_ + std::int64_t(double(time_of(r) - start_capture_) / options_.speed);
      if (t > now_ns) break;
      ++next_;
      if (r.kind == RecordKind::Unplug) {
        flush(t, events);
        hub_.set_state(source_, DeviceState::Disconnected, "unplugged (replay marker)", t);
        unplugged_ = true;
      } else if (r.kind == RecordKind::Replug) {
        hub_.set_state(source_, DeviceState::Connected, "replugged (replay marker)", t);
        unplugged_ = false;
        reset();
      } else if (unplugged_) {
        hub_.add_counters(source_, 1, 1);  // data while unplugged: cannot happen live, ignore and count
      } else {
        decode(r, t, events);
      }
    }
    flush(now_ns, events);
    if (next_ >= records_.size()) {
      done_ = true;
      if (truncated_)
        hub_.set_state(source_, DeviceState::Disconnected, "capture cut off (device vanished)", now_ns);
      else if (!unplugged_)
        hub_.set_state(source_, DeviceState::Ended, "end of capture", now_ns);
    }
    return !done_;
  }

 protected:
  virtual std::int64_t time_of(const Record& r) const = 0;
  virtual void reset() = 0;
  virtual void decode(const Record& r, std::int64_t t, std::vector<DeviceEvent>& out) = 0;
  virtual void finish(std::int64_t /*now*/, std::vector<DeviceEvent>& /*out*/) {}
  void flush(std::int64_t now, std::vector<DeviceEvent>& events) {
    finish(now, events);
    hub_.push(source_, events);
  }

  HubCore& hub_;
  std::uint32_t source_;

 private:
  std::vector<Record> records_;
  bool truncated_;
  ReplayOptions options_;
  std::size_t next_ = 0;
  bool started_ = false, done_ = false, unplugged_ = false;
  std::int64_t start_now_ = 0, start_capture_ = 0;
};

class HidReplay : public RecordReplay<HidRecord> {
 public:
  HidReplay(HubCore& hub, std::uint32_t source, HidRecording rec, const DeviceConfig& config, ReplayOptions options)
      : RecordReplay(hub, source, std::move(rec.records), rec.truncated, options),
        config_(config), identity_(rec.identity), descriptor_(std::move(rec.descriptor)) {
    reset();  // builds (and so validates) the decoder now, so add_replay reports a bad descriptor
  }

 protected:
  std::int64_t time_of(const HidRecord& r) const override { return r.time_ns; }
  void reset() override {
    if (decoder_) base_ = {base_.reports + decoder_->counters().reports, base_.ignored + decoder_->counters().ignored, {}};
    decoder_ = make_hid_decoder(config_, identity_, descriptor_);
  }
  void decode(const HidRecord& r, std::int64_t t, std::vector<DeviceEvent>& out) override {
    decoder_->decode(r.bytes, t, out);
    DecodeCounters c = decoder_->counters();
    c.reports += base_.reports;
    c.ignored += base_.ignored;
    hub_.set_counters(source_, c);
  }

 private:
  const DeviceConfig& config_;
  DeviceIdentity identity_;
  std::vector<std::uint8_t> descriptor_;
  std::unique_ptr<HidDecoder> decoder_;
  DecodeCounters base_;
};

class EvdevReplay : public RecordReplay<EvdevRecord> {
 public:
  EvdevReplay(HubCore& hub, std::uint32_t source, EvdevRecording rec, ReplayOptions options)
      : RecordReplay(hub, source, std::move(rec.records), rec.truncated, options), abs_(std::move(rec.abs)) {}

 protected:
  std::int64_t time_of(const EvdevRecord& r) const override { return r.event.time_ns; }
  void reset() override { decoder_ = EvdevDecoder(abs_); }
  void decode(const EvdevRecord& r, std::int64_t t, std::vector<DeviceEvent>& out) override {
    EvdevEvent e = r.event;
    e.time_ns = t;
    std::uint64_t before = decoder_.counters().reports;
    decoder_.feed(e, out);
    hub_.add_counters(source_, decoder_.counters().reports - before, 0);
  }

 private:
  std::map<std::uint16_t, EvdevAbsRange> abs_;
  EvdevDecoder decoder_;
};

class GpioReplay : public RecordReplay<GpioRecord> {
 public:
  GpioReplay(HubCore& hub, std::uint32_t source, GpioRecording rec, const DeviceConfig& config, ReplayOptions options)
      : RecordReplay(hub, source, std::move(rec.records), rec.truncated, options),
        config_(config), initial_(std::move(rec.initial_levels)), decoder_(config.gpio, initial_) {}

 protected:
  std::int64_t time_of(const GpioRecord& r) const override { return r.time_ns; }
  void reset() override { decoder_ = GpioDeviceDecoder(config_.gpio, initial_); }
  void decode(const GpioRecord& r, std::int64_t t, std::vector<DeviceEvent>& out) override {
    decoder_.edge(r.line, r.level, t, out);
    hub_.add_counters(source_, 1, 0);
  }
  void finish(std::int64_t now, std::vector<DeviceEvent>& out) override { decoder_.advance(now, out); }

 private:
  const DeviceConfig& config_;
  std::vector<int> initial_;
  GpioDeviceDecoder decoder_;
};

const DeviceConfig& require_config(const BindingsConfig& config, const DeviceIdentity& id, DeviceFamily family,
                                   const std::string& path) {
  const DeviceConfig* d = find_device_config(config, id, family);
  if (!d)
    throw InputError(path + ": no device entry in the bindings matches the recorded device " + id_text(id) +
                     (family == DeviceFamily::Gpio ? " (GPIO captures match a device by name)" : ""));
  return *d;
}

}  // namespace

std::vector<std::unique_ptr<ReplaySource>> open_replay(const std::string& path, const BindingsConfig& config,
                                                       HubCore& hub, ReplayOptions options) {
  if (!(options.speed > 0)) throw InputError("replay speed must be positive");
  std::string text = read_text_file(path);
  std::vector<std::unique_ptr<ReplaySource>> sources;
  // A device nobody bound: listed under its recorded name with "no bindings", nothing replayed.
  auto unbound = [&](const DeviceIdentity& id, DeviceFamily family, DriverKind driver) {
    if (!options.unbound || find_device_config(config, id, family)) return false;
    DeviceConfig& d = options.unbound->emplace_back();
    d.name = id.name.empty() ? id_text(id) : id.name;
    d.driver = driver;
    d.origin = path;
    std::uint32_t sid = hub.add_source(d, "replay:" + path, true);
    hub.set_state(sid, DeviceState::Connected, "no bindings", 0);
    return true;
  };
  switch (detect_recording_format(text, path)) {
    case RecordingFormat::HidRecorder:
      for (HidRecording& rec : parse_hid_recording(text, path)) {
        if (unbound(rec.identity, DeviceFamily::Hidraw, DriverKind::Hid)) continue;
        const DeviceConfig& d = require_config(config, rec.identity, DeviceFamily::Hidraw, path);
        make_hid_decoder(d, rec.identity, rec.descriptor);  // validate before the HUD lists the device
        std::uint32_t id = hub.add_source(d, "replay:" + path, true);
        sources.push_back(std::make_unique<HidReplay>(hub, id, std::move(rec), d, options));
      }
      break;
    case RecordingFormat::Evemu: {
      EvdevRecording rec = parse_evemu_recording(text, path);
      if (unbound(rec.identity, DeviceFamily::Evdev, DriverKind::Evdev)) break;
      const DeviceConfig& d = require_config(config, rec.identity, DeviceFamily::Evdev, path);
      std::uint32_t id = hub.add_source(d, "replay:" + path, true);
      sources.push_back(std::make_unique<EvdevReplay>(hub, id, std::move(rec), options));
      break;
    }
    case RecordingFormat::GpioEdges: {
      GpioRecording rec = parse_gpio_recording(text, path);
      DeviceIdentity ident;
      ident.name = rec.device_name;
      const DeviceConfig& d = require_config(config, ident, DeviceFamily::Gpio, path);
      std::uint32_t id = hub.add_source(d, "replay:" + path, true);
      sources.push_back(std::make_unique<GpioReplay>(hub, id, std::move(rec), d, options));
      break;
    }
  }
  return sources;
}

}  // namespace fdvr
