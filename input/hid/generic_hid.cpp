#include "input/hid/generic_hid.h"

#include <cmath>

#include "input/hid/usage_names.h"
#include "platform/error.h"

namespace fdvr {

GenericHidDecoder::GenericHidDecoder(ReportDescriptor descriptor, GenericHidOptions options)
    : descriptor_(std::move(descriptor)), options_(std::move(options)) {
  for (std::size_t fi = 0; fi < descriptor_.fields.size(); ++fi) {
    const HidField& f = descriptor_.fields[fi];
    if (f.type != HidReportType::Input || f.is_constant()) continue;
    if (!f.is_variable()) {
      arrays_.push_back({fi, {}});
      continue;
    }
    for (std::uint32_t e = 0; e < f.count; ++e) {
      std::uint32_t usage = f.usage(e);
      if (usage == 0) continue;
      Channel c{fi, e, name_for(usage), Mode::Absolute};
      std::string base = hid_input_name(usage);
      auto wants = [&](const std::set<std::string>& s) { return s.count(base) || s.count(c.name); };
      bool binary = f.logical_min == 0 && f.logical_max == 1 && !f.is_relative();
      if (wants(options_.counters)) c.mode = Mode::Counter;
      else if (wants(options_.force_absolute)) c.mode = Mode::Absolute;
      else if (wants(options_.force_relative)) c.mode = Mode::Relative;
      else if (binary) c.mode = Mode::Button;
      else if (f.is_relative()) c.mode = Mode::Relative;
      c.min = f.logical_min;
      c.max = f.logical_max;
      if (options_.physical_units && f.logical_max != f.logical_min && c.mode != Mode::Button) {
        double exponent = std::pow(10.0, f.unit_exponent);
        // In double: a descriptor's 32-bit extents can differ by more than an int holds (found by fuzzing).
        c.scale = (double(f.physical_max) - double(f.physical_min)) / (double(f.logical_max) - double(f.logical_min)) *
                  exponent;
        c.offset = c.mode == Mode::Absolute ? f.physical_min * exponent - f.logical_min * c.scale : 0.0;
        c.min = f.logical_min * c.scale + c.offset;
        c.max = f.logical_max * c.scale + c.offset;
      }
      channels_.push_back(std::move(c));
    }
  }
}

std::string GenericHidDecoder::name_for(std::uint32_t usage) const {
  std::string base = hid_input_name(usage);
  auto it = options_.rename.find(base);
  return it == options_.rename.end() ? base : it->second;
}

std::vector<HidInputInfo> GenericHidDecoder::inputs() const {
  std::vector<HidInputInfo> list;
  for (const Channel& c : channels_) {
    InputKind kind = c.mode == Mode::Button ? InputKind::Button
                     : c.mode == Mode::Absolute ? InputKind::Absolute : InputKind::Relative;
    list.push_back({c.name, kind, c.min, c.max, descriptor_.fields[c.field].report_id});
  }
  for (const ArrayChannel& a : arrays_) {
    const HidField& f = descriptor_.fields[a.field];
    for (std::uint32_t i = 0; i < f.usage_count() && i < 512; ++i)
      if (std::uint32_t u = f.usage(i)) list.push_back({name_for(u), InputKind::Button, 0, 1, f.report_id});
  }
  return list;
}

std::vector<std::uint8_t> GenericHidDecoder::led_report(bool on) const {
  // The first 1-bit output field on the LED page (0x08): a generic "indicator" the device exposes.
  for (const HidField& f : descriptor_.fields) {
    if (f.type != HidReportType::Output || f.is_constant() || hid_usage_page(f.usage(0)) != 0x08 || f.bit_size != 1)
      continue;
    std::size_t bytes = descriptor_.report_bytes(HidReportType::Output, f.report_id);
    std::vector<std::uint8_t> report(bytes, 0);
    std::size_t base = descriptor_.uses_report_ids ? 1 : 0;
    if (base) report[0] = f.report_id;
    if (on) report[base + f.bit_offset / 8] |= std::uint8_t(1u << (f.bit_offset % 8));
    return report;
  }
  return {};
}

bool GenericHidDecoder::decode_report(const std::uint8_t* data, std::size_t size, std::int64_t time_ns,
                                      std::vector<DeviceEvent>& out, std::string& problem) {
  if (size == 0) {
    problem = "empty report";
    return false;
  }
  std::uint8_t id = 0;
  const std::uint8_t* payload = data;
  std::size_t payload_size = size;
  if (descriptor_.uses_report_ids) {
    id = data[0];
    ++payload;
    --payload_size;
  }
  if (!descriptor_.has_input_report(id)) {
    problem = "unknown report ID " + std::to_string(id);
    return false;
  }
  std::size_t expected = descriptor_.report_bytes(HidReportType::Input, id);
  if (size != expected) {
    problem = "report " + std::to_string(id) + " is " + std::to_string(size) + " bytes, the descriptor says " +
              std::to_string(expected);
    return false;
  }
  for (Channel& c : channels_) {
    const HidField& f = descriptor_.fields[c.field];
    if (f.report_id != id) continue;
    std::int64_t v = 0;
    if (!extract_bits(payload, payload_size, f.bit_offset + c.element * f.bit_size, f.bit_size, f.is_signed(), v))
      continue;
    bool in_range = v >= f.logical_min && v <= f.logical_max;
    if (!in_range && (f.has_null_state() || c.mode == Mode::Button)) continue;  // "no data" this report
    DeviceEvent e;
    e.input = c.name;
    e.time_ns = time_ns;
    switch (c.mode) {
      case Mode::Relative:
        if (v == 0) continue;
        e.kind = InputKind::Relative;
        e.value = v * c.scale;
        break;
      case Mode::Counter: {
        std::int64_t span = std::int64_t(f.logical_max) - f.logical_min + 1;
        bool first = !c.has_last;
        std::int64_t delta = v - c.last;
        c.has_last = true;
        c.last = v;
        if (first || span <= 1) continue;
        // The shortest way round the counter: +1 from max to min, -1 from min to max.
        delta = ((delta % span) + span) % span;
        if (delta > span / 2) delta -= span;
        if (delta == 0) continue;
        e.kind = InputKind::Relative;
        e.value = delta * c.scale;
        break;
      }
      case Mode::Absolute:
      case Mode::Button:
        if (c.has_last && c.last == v) continue;
        if (!c.has_last && c.mode == Mode::Button && v == 0) {  // a released button is the resting state
          c.has_last = true;
          c.last = 0;
          continue;
        }
        c.has_last = true;
        c.last = v;
        e.kind = c.mode == Mode::Button ? InputKind::Button : InputKind::Absolute;
        e.value = c.mode == Mode::Button ? double(v != 0) : v * c.scale + c.offset;
        e.min = c.mode == Mode::Button ? 0 : c.min;
        e.max = c.mode == Mode::Button ? 1 : c.max;
        break;
    }
    out.push_back(std::move(e));
  }
  for (ArrayChannel& a : arrays_) {
    const HidField& f = descriptor_.fields[a.field];
    if (f.report_id != id) continue;
    std::set<std::uint32_t> now;
    for (std::uint32_t i = 0; i < f.count; ++i) {
      std::int64_t v = 0;
      if (!extract_bits(payload, payload_size, f.bit_offset + i * f.bit_size, f.bit_size, f.is_signed(), v)) continue;
      if (v < f.logical_min || v > f.logical_max) continue;  // out of range = no usage (HID 1.11 6.2.2.5)
      std::uint32_t u = f.usage(std::uint32_t(v - f.logical_min));
      // Keyboard page 0x00-0x03 are "no event" / error roll-over codes, not keys.
      if (u == 0 || (hid_usage_page(u) == 0x07 && hid_usage_id(u) <= 3) || hid_usage_id(u) == 0) continue;
      now.insert(u);
    }
    for (std::uint32_t u : a.pressed)
      if (!now.count(u)) out.push_back({0, name_for(u), InputKind::Button, 0.0, 0, 1, time_ns});
    for (std::uint32_t u : now)
      if (!a.pressed.count(u)) out.push_back({0, name_for(u), InputKind::Button, 1.0, 0, 1, time_ns});
    a.pressed = std::move(now);
  }
  return true;
}

GenericHidDecoder make_radial_decoder(ReportDescriptor descriptor, GenericHidOptions options) {
  bool has_dial = false;
  for (const HidField& f : descriptor.fields)
    if (f.type == HidReportType::Input)
      for (std::uint32_t e = 0; e < f.count; ++e)
        if (f.usage(e) == hid_usage(0x01, 0x37)) has_dial = true;
  if (!has_dial)
    throw InputError("radial controller: the report descriptor has no Dial (usage page 0x01, usage 0x37) input");
  options.physical_units = true;
  return GenericHidDecoder(std::move(descriptor), std::move(options));
}

}  // namespace fdvr
