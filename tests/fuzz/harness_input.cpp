// Hardware input harnesses: what a device (or a capture of one) can send. Reports arrive exactly as
// read() on hidraw returns them; a decoder must ignore what it does not understand, never crash.
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "harnesses.h"
#include "fuzz_util.h"
#include "platform/error.h"

#include "input/bindings/bindings_file.h"
#include "input/evdev/evdev_decoder.h"
#include "input/gpio/gpio_device.h"
#include "input/hid/generic_hid.h"
#include "input/hid/report_descriptor.h"
#include "input/hid/shuttle.h"
#include "input/hid/spacemouse.h"

namespace fdvr::fuzz {
namespace {

// Splits the rest of the input into reports: a length byte, then that many bytes.
std::vector<std::vector<std::uint8_t>> take_reports(ByteReader& in) {
  std::vector<std::vector<std::uint8_t>> reports;
  while (!in.empty()) {
    std::size_t n = in.take<std::uint8_t>();
    std::string bytes = in.take_bytes(n);
    reports.emplace_back(bytes.begin(), bytes.end());
  }
  return reports;
}

void feed(HidDecoder& decoder, const std::vector<std::vector<std::uint8_t>>& reports) {
  std::vector<DeviceEvent> out;
  std::int64_t t = 0;
  for (const auto& r : reports) {
    decoder.decode(r, t += 1'000'000, out);
    if (out.size() > 100000) out.clear();
  }
  decoder.led_report(true);
  decoder.led_report(false);
}

// Everything a caller may ask of a parsed descriptor.
void exercise(const ReportDescriptor& d) {
  for (const HidField& f : d.fields) {
    std::uint32_t n = std::min<std::uint32_t>(f.usage_count(), 64) + 2;
    for (std::uint32_t i = 0; i < n; ++i) f.usage(i);
    d.report_bytes(f.type, f.report_id);
    d.has_input_report(f.report_id);
  }
}

}  // namespace

void report_descriptor(const std::uint8_t* data, std::size_t size) {
  try {
    ReportDescriptor d = parse_report_descriptor(data, size);
    exercise(d);
    GenericHidDecoder decoder(d);
    decoder.inputs();
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

// Input: flags byte, descriptor length (uint16 LE), the descriptor, then length-prefixed reports.
//   flags 1: physical units, 2: radial-controller decoder, 4: every input a wrap-around counter,
//         8: every input forced relative, 16: forced absolute.
void generic_hid(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  std::uint8_t flags = in.take<std::uint8_t>();
  std::size_t length = in.take<std::uint16_t>();
  std::string desc = in.take_bytes(length);
  auto reports = take_reports(in);
  try {
    ReportDescriptor d = parse_report_descriptor(reinterpret_cast<const std::uint8_t*>(desc.data()), desc.size());
    GenericHidOptions options;
    options.physical_units = flags & 1;
    if (flags & (4 | 8 | 16)) {
      for (const HidInputInfo& info : GenericHidDecoder(d).inputs()) {
        if (flags & 4) options.counters.insert(info.name);
        if (flags & 8) options.force_relative.insert(info.name);
        if (flags & 16) options.force_absolute.insert(info.name);
      }
    }
    GenericHidDecoder decoder = (flags & 2) ? make_radial_decoder(d, options) : GenericHidDecoder(d, options);
    decoder.inputs();
    feed(decoder, reports);
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

void spacemouse(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  SpaceMouseDecoder decoder;
  feed(decoder, take_reports(in));
}

// Input: model byte (mod 3), then length-prefixed reports.
void shuttle(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const ShuttleModel models[] = {ShuttleModel::Xpress, ShuttleModel::ProV1, ShuttleModel::ProV2};
  ShuttleDecoder decoder(models[in.take<std::uint8_t>() % 3]);
  feed(decoder, take_reports(in));
}

// Input: count byte (mod 5) of absolute ranges (code u16, min i32, max i32), then kernel events
// (type u16, code u16, value i32, time step u16 in microseconds).
void evdev(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  std::map<std::uint16_t, EvdevAbsRange> abs;
  for (int n = in.take<std::uint8_t>() % 5; n > 0; --n) {
    std::uint16_t code = in.take<std::uint16_t>();
    EvdevAbsRange r;
    r.min = in.take<std::int32_t>();
    r.max = in.take<std::int32_t>();
    abs[code] = r;
  }
  EvdevDecoder decoder(abs);
  std::vector<DeviceEvent> out;
  std::int64_t t = 0;
  while (!in.empty()) {
    EvdevEvent e;
    e.type = in.take<std::uint16_t>();
    e.code = in.take<std::uint16_t>();
    e.value = in.take<std::int32_t>();
    e.time_ns = t += std::int64_t(in.take<std::uint16_t>()) * 1000;
    decoder.feed(e, out);
    if (out.size() > 100000) out.clear();
  }
}

// Input: a config byte (encoder or button, step mode, rest state, inversion, active low), a debounce byte
// (ms, as the bindings allow 0..1000), two initial levels, then edges (line, level, time step in us) as
// 4 bytes each. Only values the bindings parser accepts reach the decoder, as on the kiosk; the edge
// bytes are not filtered, like the lines of a capture.
void gpio(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  std::uint8_t c = in.take<std::uint8_t>();
  GpioConfig config;
  config.encoder = c & 1;
  const int steps[] = {1, 2, 4, 4};
  config.quadrature.transitions_per_detent = steps[(c >> 1) & 3];
  config.quadrature.rest_state = (c >> 3) & 3;
  config.quadrature.invert = c & 0x20;
  config.active_low = c & 0x40;
  config.debounce_ns = std::int64_t(in.take<std::uint8_t>()) * 4'000'000;
  std::vector<int> initial = {in.take<std::uint8_t>() & 1, in.take<std::uint8_t>() & 1};
  if (!config.encoder) initial.resize(1);
  try {
    GpioDeviceDecoder decoder(config, initial);
    std::vector<DeviceEvent> out;
    std::int64_t t = 0;
    while (!in.empty()) {
      int line = static_cast<std::int8_t>(in.take<std::uint8_t>());
      int level = static_cast<std::int8_t>(in.take<std::uint8_t>());
      t += std::int64_t(in.take<std::uint16_t>()) * 1000;
      decoder.edge(line, level, t, out);
      decoder.advance(t, out);
      if (out.size() > 100000) out.clear();
    }
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

void bindings(const std::uint8_t* data, std::size_t size) {
  try {
    parse_bindings(as_text(data, size), "bindings.toml");
  } catch (const InputError& e) {
    note_rejected(e.what());
  }
}

}  // namespace fdvr::fuzz
