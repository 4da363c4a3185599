// Kernel input devices through libevdev: the Griffin PowerMate (no hidraw node: its own driver binds)
// and keyboard-style pedals and knob boxes, grabbed (EVIOCGRAB) so their keys do not reach the console.
#include <libevdev/libevdev.h>

#include <dirent.h>
#include <fcntl.h>
#include <linux/input.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>

#include "input/evdev/evdev_decoder.h"
#include "input/live/clock.h"
#include "input/live/live_backends.h"

namespace fdvr {

namespace {

std::string sysfs_line(const std::string& path) {
  std::string v;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    char buf[256];
    if (std::fgets(buf, sizeof buf, f)) v = buf;
    std::fclose(f);
  }
  while (!v.empty() && (v.back() == '\n' || v.back() == '\r')) v.pop_back();
  return v;
}

// Name and IDs of /dev/input/NODE from /sys/class/input/NODE/device (readable by anyone).
bool sysfs_identity(const std::string& node, DeviceIdentity& id) {
  const std::string dir = "/sys/class/input/" + node + "/device/";
  const std::string bus = sysfs_line(dir + "id/bustype"), vid = sysfs_line(dir + "id/vendor"),
                    pid = sysfs_line(dir + "id/product");
  if (bus.empty() || vid.empty() || pid.empty()) return false;
  id.name = sysfs_line(dir + "name");
  id.bus = std::uint16_t(std::strtoul(bus.c_str(), nullptr, 16));
  id.vid = std::uint16_t(std::strtoul(vid.c_str(), nullptr, 16));
  id.pid = std::uint16_t(std::strtoul(pid.c_str(), nullptr, 16));
  return true;
}

}  // namespace

std::vector<FoundDevice> enumerate_evdev() {
  std::vector<FoundDevice> found;
  DIR* dir = opendir("/dev/input");
  if (!dir) return found;
  while (dirent* e = readdir(dir)) {
    if (std::strncmp(e->d_name, "event", 5) != 0) continue;
    std::string path = std::string("/dev/input/") + e->d_name;
    int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      // No permission: still listed, from sysfs, so that a bound device says why it cannot be used (the reader's
      // open fails with the udev hint) instead of silently never appearing.
      if (errno == EACCES) {
        FoundDevice f;
        if (sysfs_identity(e->d_name, f.identity)) {
          f.identity.path = path;
          found.push_back(std::move(f));
        }
      }
      continue;
    }
    libevdev* dev = nullptr;
    if (libevdev_new_from_fd(fd, &dev) == 0) {
      FoundDevice f;
      f.identity.path = path;
      f.identity.name = libevdev_get_name(dev) ? libevdev_get_name(dev) : "";
      f.identity.bus = std::uint16_t(libevdev_get_id_bustype(dev));
      f.identity.vid = std::uint16_t(libevdev_get_id_vendor(dev));
      f.identity.pid = std::uint16_t(libevdev_get_id_product(dev));
      found.push_back(std::move(f));
      libevdev_free(dev);
    }
    close(fd);
  }
  closedir(dir);
  return found;
}

void run_evdev_reader(const DeviceConfig& config, const DeviceIdentity& id, std::uint32_t source, HubCore& hub,
                      const std::atomic<bool>& stop) {
  // Read-write so the PowerMate LED can be set; read-only is enough for everything else.
  int fd = open(id.path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fd = open(id.path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    hub.set_state(source, DeviceState::Failed,
                  "cannot open " + id.path + " (" + std::strerror(errno) + "): install config/udev rules",
                  monotonic_now_ns());
    return;
  }
  libevdev* dev = nullptr;
  if (int rc = libevdev_new_from_fd(fd, &dev); rc < 0) {
    hub.set_state(source, DeviceState::Failed, "libevdev: " + std::string(std::strerror(-rc)), monotonic_now_ns());
    close(fd);
    return;
  }
  libevdev_set_clock_id(dev, CLOCK_MONOTONIC);
  if (config.grab && libevdev_grab(dev, LIBEVDEV_GRAB) < 0)
    hub.set_state(source, DeviceState::Connected, "could not grab (another program holds it?)", monotonic_now_ns());
  std::map<std::uint16_t, EvdevAbsRange> abs;
  for (unsigned code = 0; code <= ABS_MAX; ++code)
    if (const input_absinfo* info = libevdev_get_abs_info(dev, code)) abs[std::uint16_t(code)] = {info->minimum, info->maximum};
  if (config.led && libevdev_has_event_code(dev, EV_MSC, MSC_PULSELED)) {
    input_event led[2] = {};
    led[0].type = EV_MSC;
    led[0].code = MSC_PULSELED;
    led[0].value = powermate_led_value(0x80);
    led[1].type = EV_SYN;
    led[1].code = SYN_REPORT;
    if (write(fd, led, sizeof led) < 0) { /* LED is cosmetic: read-only node */ }
  }
  hub.set_state(source, DeviceState::Connected, "", monotonic_now_ns());
  EvdevDecoder decoder(abs);
  std::vector<DeviceEvent> events;
  std::string why = "device gone";
  unsigned flag = LIBEVDEV_READ_FLAG_NORMAL;
  while (!stop) {
    pollfd p{fd, POLLIN, 0};
    int pr = poll(&p, 1, 100);
    if (pr < 0 && errno != EINTR) { why = std::strerror(errno); break; }
    if (pr <= 0) continue;
    // A removed device polls as POLLHUP together with the events still queued for this reader: read those
    // first (the last turn before an unplug counts), then end.
    const bool gone = (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0;
    input_event ev;
    int rc;
    while ((rc = libevdev_next_event(dev, flag, &ev)) >= 0) {
      // After SYN_DROPPED libevdev replays the device's current state as SYNC events: feeding them keeps
      // the decoder's view exact.
      flag = rc == LIBEVDEV_READ_STATUS_SYNC ? LIBEVDEV_READ_FLAG_SYNC : LIBEVDEV_READ_FLAG_NORMAL;
      decoder.feed({ev.type, ev.code, ev.value, std::int64_t(ev.input_event_sec) * 1'000'000'000 + ev.input_event_usec * 1000},
                   events);
    }
    if (rc == -EAGAIN && flag == LIBEVDEV_READ_FLAG_SYNC) flag = LIBEVDEV_READ_FLAG_NORMAL;
    hub.set_counters(source, decoder.counters());
    hub.push(source, events);
    if (rc != -EAGAIN) { why = rc == -ENODEV ? "device gone" : std::strerror(-rc); break; }
    if (gone) break;
  }
  if (config.grab) libevdev_grab(dev, LIBEVDEV_UNGRAB);
  libevdev_free(dev);
  close(fd);
  hub.set_state(source, stop ? DeviceState::Waiting : DeviceState::Disconnected, stop ? "stopped" : why, monotonic_now_ns());
}

}  // namespace fdvr
