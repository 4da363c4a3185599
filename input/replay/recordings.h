// Captures of real devices, in the formats other tools use, so a bug report from the field can be
// replayed through the very decoders that run on the kiosk:
//   hidraw  hid-tools hid-recorder text: `R:` descriptor, `N:` name, `I: bus vid pid`, `E: sec.usec len bytes`
//   evdev   evemu-record text: `N:`, `I: bus vid pid version`, `A: code min max fuzz flat [res]`,
//           `E: sec.usec type code value` (type/code hex, value decimal)
//   GPIO    focusdvr edge log (documented in input/README.md):
//             # focusdvr-gpio-edges 1
//             N: <device name in the bindings file>
//             L: <index> <level at start>     (index 0 = encoder A / the switch, 1 = encoder B)
//             E: <sec>.<fraction> <index> <level>
// Unplug simulation, all three formats: a comment line `# focusdvr: unplug` (the device vanishes after
// the previous event) and `# focusdvr: replug` (it comes back: decoders start afresh); a file that ends
// in the middle of a line (a capture cut off when the device vanished) ends with an implicit unplug.
// Parsers throw fdvr::InputError naming file and line for malformed content.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "input/bindings/device_config.h"
#include "input/evdev/evdev_decoder.h"

namespace fdvr {

enum class RecordKind { Data, Unplug, Replug };

struct HidRecord {
  RecordKind kind = RecordKind::Data;
  std::int64_t time_ns = 0;
  std::vector<std::uint8_t> bytes;
};

struct HidRecording {
  DeviceIdentity identity;
  std::vector<std::uint8_t> descriptor;
  std::vector<HidRecord> records;
  bool truncated = false;  // the file ended inside a line
};

struct EvdevRecord {
  RecordKind kind = RecordKind::Data;
  EvdevEvent event;
};

struct EvdevRecording {
  DeviceIdentity identity;
  std::map<std::uint16_t, EvdevAbsRange> abs;
  std::vector<EvdevRecord> records;
  bool truncated = false;
};

struct GpioRecord {
  RecordKind kind = RecordKind::Data;
  std::int64_t time_ns = 0;
  int line = 0;
  int level = 0;
};

struct GpioRecording {
  std::string device_name;
  std::vector<int> initial_levels;
  std::vector<GpioRecord> records;
  bool truncated = false;
};

enum class RecordingFormat { HidRecorder, Evemu, GpioEdges };
// Decides from the content (first lines), not the file name. Throws InputError when it cannot tell.
RecordingFormat detect_recording_format(const std::string& text, const std::string& origin);

// A hid-recorder file may hold several devices (`D: n` lines): one recording each.
std::vector<HidRecording> parse_hid_recording(const std::string& text, const std::string& origin);
EvdevRecording parse_evemu_recording(const std::string& text, const std::string& origin);
GpioRecording parse_gpio_recording(const std::string& text, const std::string& origin);

std::string read_text_file(const std::string& path);  // throws InputError

// Writers, for --record and for tests.
std::string hid_recording_header(const DeviceIdentity& id, const std::vector<std::uint8_t>& descriptor);
std::string hid_recording_event(std::int64_t time_ns, const std::uint8_t* bytes, std::size_t size);
std::string evemu_recording_header(const DeviceIdentity& id, const std::map<std::uint16_t, EvdevAbsRange>& abs);
std::string evemu_recording_event(const EvdevEvent& e);
std::string gpio_recording_header(const std::string& device_name, const std::vector<int>& initial_levels);
std::string gpio_recording_event(std::int64_t time_ns, int line, int level);

}  // namespace fdvr
