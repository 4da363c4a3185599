// GPIO lines through libgpiod 1.6 (v1 API). Both edges are requested; each event's level is the one
// the kernel sampled (the v1 uAPI reports edge type = level read), and timestamps are CLOCK_MONOTONIC
// on Linux >= 5.7 (all JetPack 5/6 kernels). The lines' event fds are polled together, so an encoder may
// even span two chips (Orin's main and AON controllers).
#include <gpiod.h>
#include <poll.h>

#include <cerrno>
#include <cstring>

#include "input/gpio/gpio_device.h"
#include "input/live/clock.h"
#include "input/live/live_backends.h"

namespace fdvr {
namespace {

int bias_flags(const std::string& bias) {
  if (bias == "pull-up") return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
  if (bias == "pull-down") return GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
  if (bias == "disable") return GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
  return 0;
}

}  // namespace

void run_gpio_reader(const DeviceConfig& config, std::uint32_t source, HubCore& hub, const std::atomic<bool>& stop) {
  std::vector<gpiod_chip*> chips;
  std::vector<gpiod_line*> lines;
  auto cleanup = [&] {
    for (gpiod_line* l : lines) gpiod_line_release(l);
    for (gpiod_chip* c : chips) gpiod_chip_close(c);
  };
  for (const GpioLineRef& ref : config.gpio.lines) {
    gpiod_chip* chip = gpiod_chip_open_lookup(ref.chip.c_str());
    if (!chip) {
      hub.set_state(source, DeviceState::Waiting, "no GPIO chip '" + ref.chip + "': " + std::strerror(errno), monotonic_now_ns());
      cleanup();
      return;
    }
    chips.push_back(chip);
    gpiod_line* line = ref.offset >= 0 ? gpiod_chip_get_line(chip, unsigned(ref.offset)) : gpiod_chip_find_line(chip, ref.name.c_str());
    if (!line || gpiod_line_request_both_edges_events_flags(line, "focusdvr", bias_flags(config.gpio.bias)) < 0) {
      hub.set_state(source, DeviceState::Failed, "cannot request GPIO line " + ref.describe() + ": " + std::strerror(errno),
                    monotonic_now_ns());
      cleanup();
      return;
    }
    lines.push_back(line);
  }
  std::vector<int> initial;
  for (gpiod_line* l : lines) initial.push_back(gpiod_line_get_value(l));
  GpioDeviceDecoder decoder(config.gpio, initial);
  hub.set_state(source, DeviceState::Connected, "", monotonic_now_ns());
  std::vector<pollfd> fds;
  for (gpiod_line* l : lines) fds.push_back({gpiod_line_event_get_fd(l), POLLIN, 0});
  std::vector<DeviceEvent> events;
  int timeout_ms = config.gpio.encoder ? 100 : int(std::max<std::int64_t>(1, config.gpio.debounce_ns / 1'000'000));
  std::string why;
  while (!stop) {
    int pr = poll(fds.data(), fds.size(), timeout_ms);
    if (pr < 0 && errno != EINTR) { why = std::strerror(errno); break; }
    for (std::size_t i = 0; pr > 0 && i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      gpiod_line_event ev;
      if (gpiod_line_event_read_fd(fds[i].fd, &ev) < 0) { why = std::strerror(errno); break; }
      std::int64_t t = std::int64_t(ev.ts.tv_sec) * 1'000'000'000 + ev.ts.tv_nsec;
      decoder.edge(int(i), ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE ? 1 : 0, t, events);
      hub.add_counters(source, 1, 0);
    }
    if (!why.empty()) break;
    decoder.advance(monotonic_now_ns(), events);
    hub.push(source, events);
  }
  cleanup();
  hub.set_state(source, stop ? DeviceState::Waiting : DeviceState::Disconnected, stop ? "stopped" : why, monotonic_now_ns());
}

}  // namespace fdvr
