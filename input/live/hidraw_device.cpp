// hidraw through hidapi (hidraw backend). hidapi 0.13.1 (Debian 12) has no hid_get_report_descriptor,
// so the descriptor is read from sysfs, where hidapi itself reads it and no extra privilege is needed.
#include <hidapi.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>

#include "input/hub/decoder_factory.h"
#include "input/live/clock.h"
#include "input/live/live_backends.h"
#include "input/replay/recordings.h"
#include "platform/error.h"

namespace fdvr {
namespace {

std::mutex& hidapi_mutex() {  // hidapi enumerate/open/close are not thread-safe (hidapi #532)
  static std::mutex m;
  return m;
}

std::string narrow(const wchar_t* w) {
  std::string s;
  for (; w && *w; ++w) s += *w < 128 ? char(*w) : '?';
  return s;
}

std::vector<std::uint8_t> sysfs_descriptor(const std::string& path) {
  std::string node = path.substr(path.rfind('/') + 1);  // hidrawN
  std::ifstream in("/sys/class/hidraw/" + node + "/device/report_descriptor", std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

std::vector<FoundDevice> enumerate_hidraw() {
  std::lock_guard<std::mutex> lock(hidapi_mutex());
  std::vector<FoundDevice> found;
  if (hid_init() != 0) return found;
  hid_device_info* list = hid_enumerate(0, 0);
  for (hid_device_info* d = list; d; d = d->next) {
    // The hidraw backend lists one entry per top-level collection, all with the same path.
    bool seen = false;
    for (auto& f : found) seen |= f.identity.path == d->path;
    if (seen) continue;
    FoundDevice f;
    f.identity.path = d->path;
    f.identity.vid = d->vendor_id;
    f.identity.pid = d->product_id;
    f.identity.bus = d->bus_type == HID_API_BUS_BLUETOOTH ? 5 : 3;
    std::string maker = narrow(d->manufacturer_string), product = narrow(d->product_string);
    f.identity.name = maker.empty() ? product : product.rfind(maker, 0) == 0 ? product : maker + " " + product;
    found.push_back(std::move(f));
  }
  hid_free_enumeration(list);
  return found;
}

void run_hidraw_reader(const DeviceConfig& config, const DeviceIdentity& id, std::uint32_t source, HubCore& hub,
                       const std::atomic<bool>& stop, const std::string& record_path) {
  std::vector<std::uint8_t> descriptor = sysfs_descriptor(id.path);
  std::unique_ptr<HidDecoder> decoder;
  try {
    decoder = make_hid_decoder(config, id, descriptor);
  } catch (const InputError& e) {
    hub.set_state(source, DeviceState::Failed, e.what(), monotonic_now_ns());
    return;
  }
  hid_device* dev = nullptr;
  {
    std::lock_guard<std::mutex> lock(hidapi_mutex());
    dev = hid_open_path(id.path.c_str());
  }
  if (!dev) {
    hub.set_state(source, DeviceState::Failed,
                  "cannot open " + id.path + " (" + std::strerror(errno) + "): install config/udev rules", monotonic_now_ns());
    return;
  }
  std::ofstream record;
  std::int64_t record_start = monotonic_now_ns();
  if (!record_path.empty()) {
    record.open(record_path);
    record << hid_recording_header(id, descriptor);
  }
  if (config.led) {
    std::vector<std::uint8_t> led = decoder->led_report(true);
    if (!led.empty()) hid_write(dev, led.data(), led.size());
  }
  hub.set_state(source, DeviceState::Connected, "", monotonic_now_ns());
  std::vector<std::uint8_t> buf(4096);
  std::vector<DeviceEvent> events;
  std::string why = "device gone";
  while (!stop) {
    int n = hid_read_timeout(dev, buf.data(), buf.size(), 100);
    if (n < 0) {
      why = "read failed: " + narrow(hid_error(dev));
      break;
    }
    if (n == 0) continue;
    std::int64_t t = monotonic_now_ns();
    if (record.is_open()) record << hid_recording_event(t - record_start, buf.data(), std::size_t(n)) << std::flush;
    decoder->decode(buf.data(), std::size_t(n), t, events);
    hub.set_counters(source, decoder->counters());
    hub.push(source, events);
  }
  if (stop && config.led) {
    std::vector<std::uint8_t> led = decoder->led_report(false);
    if (!led.empty()) hid_write(dev, led.data(), led.size());
  }
  {
    std::lock_guard<std::mutex> lock(hidapi_mutex());
    hid_close(dev);
  }
  if (record.is_open() && !stop) record << "# focusdvr: unplug\n";
  hub.set_state(source, stop ? DeviceState::Waiting : DeviceState::Disconnected, stop ? "stopped" : why, monotonic_now_ns());
}

}  // namespace fdvr
