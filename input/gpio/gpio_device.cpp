#include "input/gpio/gpio_device.h"

namespace fdvr {
namespace {
int level_at(const std::vector<int>& v, std::size_t i, int fallback) { return i < v.size() ? v[i] : fallback; }
}  // namespace

GpioDeviceDecoder::GpioDeviceDecoder(const GpioConfig& config, std::vector<int> initial)
    : config_(config),
      quadrature_(config.quadrature, level_at(initial, 0, 1), level_at(initial, 1, 1)),
      debouncer_(config.debounce_ns, level_at(initial, 0, config.active_low ? 1 : 0) != (config.active_low ? 1 : 0)) {}

void GpioDeviceDecoder::emit_button(const std::vector<DebouncedChange>& changes, std::vector<DeviceEvent>& out) {
  for (const DebouncedChange& c : changes) out.push_back({0, "press", InputKind::Button, double(c.level), 0, 1, c.time_ns});
}

void GpioDeviceDecoder::edge(int line, int level, std::int64_t t, std::vector<DeviceEvent>& out) {
  if (config_.encoder) {
    if (line < 0 || line > 1) return;
    if (int detent = quadrature_.edge(line, level)) out.push_back({0, "rotate", InputKind::Relative, double(detent), 0, 0, t});
    return;
  }
  if (line != 0) return;
  std::vector<DebouncedChange> changes;
  int pressed = config_.active_low ? level == 0 : level != 0;
  debouncer_.edge(pressed, t, changes);
  emit_button(changes, out);
}

void GpioDeviceDecoder::advance(std::int64_t now_ns, std::vector<DeviceEvent>& out) {
  if (config_.encoder) return;
  std::vector<DebouncedChange> changes;
  debouncer_.advance(now_ns, changes);
  emit_button(changes, out);
}

}  // namespace fdvr
