#include "input/replay/recordings.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "platform/error.h"

namespace fdvr {
namespace {

struct Line {
  std::string text;
  int number;
  bool last_unterminated;
};

std::vector<Line> split_lines(const std::string& text, bool& truncated) {
  std::vector<Line> lines;
  std::size_t pos = 0;
  int n = 0;
  truncated = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    bool unterminated = end == std::string::npos;
    std::string line = text.substr(pos, unterminated ? std::string::npos : end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back({line, ++n, unterminated});
    pos = unterminated ? text.size() : end + 1;
  }
  return lines;
}

[[noreturn]] void fail(const std::string& origin, int line, const std::string& what) {
  throw InputError(origin + ":" + std::to_string(line) + ": " + what);
}

// "sec.fraction" -> ns; the fraction may have any number of digits (hid-recorder 6, the GPIO log 9).
bool parse_time(const std::string& s, std::int64_t& ns) {
  std::size_t dot = s.find('.');
  std::string sec = s.substr(0, dot), frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  // At most 9 digits of seconds (31 years): 12 overflowed int64 nanoseconds (found by fuzzing).
  if (sec.empty() || sec.size() > 9 || frac.size() > 9) return false;
  for (char c : sec + frac)
    if (c < '0' || c > '9') return false;
  while (frac.size() < 9) frac += '0';
  ns = std::stoll(sec) * 1'000'000'000 + std::stoll(frac);
  return true;
}

bool parse_hex_byte(const std::string& s, std::uint8_t& b) {
  if (s.empty() || s.size() > 2) return false;
  unsigned v = 0;
  for (char c : s) {
    int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return false;
    v = v * 16 + unsigned(d);
  }
  b = std::uint8_t(v);
  return true;
}

bool parse_hex(const std::string& s, std::uint32_t& v) {
  if (s.empty() || s.size() > 8) return false;
  char* end = nullptr;
  v = std::uint32_t(std::strtoul(s.c_str(), &end, 16));
  return *end == 0;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> w;
  std::istringstream in(s);
  std::string x;
  while (in >> x) w.push_back(x);
  return w;
}

std::string strip_comment(const std::string& s) {
  std::size_t hash = s.find('#');
  return hash == std::string::npos ? s : s.substr(0, hash);
}

// The unplug/replug markers shared by the three formats; returns true and sets `kind` if `line` is one.
bool marker(const std::string& line, RecordKind& kind) {
  auto w = words(line);
  if (w.size() == 3 && w[0] == "#" && w[1] == "focusdvr:") {
    if (w[2] == "unplug") { kind = RecordKind::Unplug; return true; }
    if (w[2] == "replug") { kind = RecordKind::Replug; return true; }
  }
  return false;
}

std::vector<std::uint8_t> parse_byte_list(const std::vector<std::string>& w, std::size_t first, std::size_t count,
                                          const std::string& origin, int line) {
  if (w.size() < first + count)
    fail(origin, line, "declares " + std::to_string(count) + " bytes but has " + std::to_string(w.size() - first));
  if (w.size() > first + count)
    fail(origin, line, "declares " + std::to_string(count) + " bytes but has " + std::to_string(w.size() - first));
  std::vector<std::uint8_t> bytes(count);
  for (std::size_t i = 0; i < count; ++i)
    if (!parse_hex_byte(w[first + i], bytes[i])) fail(origin, line, "'" + w[first + i] + "' is not a hex byte");
  return bytes;
}

std::size_t parse_count(const std::string& s, const std::string& origin, int line) {
  if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
    fail(origin, line, "'" + s + "' is not a byte count");
  return std::stoul(s);
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RecordingFormat detect_recording_format(const std::string& text, const std::string& origin) {
  bool truncated;
  for (const Line& l : split_lines(text, truncated)) {
    if (l.text.rfind("# EVEMU", 0) == 0) return RecordingFormat::Evemu;
    if (l.text.rfind("# focusdvr-gpio-edges", 0) == 0) return RecordingFormat::GpioEdges;
    if (l.text.rfind("R:", 0) == 0 || l.text.rfind("D:", 0) == 0) return RecordingFormat::HidRecorder;
    if (l.text.rfind("E:", 0) == 0) break;
  }
  throw InputError(origin + ": not a recording focusdvr knows (hid-recorder needs an R: descriptor line, evemu a "
                   "'# EVEMU' first line, a GPIO log a '# focusdvr-gpio-edges' line)");
}

std::vector<HidRecording> parse_hid_recording(const std::string& text, const std::string& origin) {
  bool truncated;
  std::vector<Line> lines = split_lines(text, truncated);
  std::vector<HidRecording> devices(1);
  std::size_t current = 0;
  for (const Line& l : lines) {
    HidRecording& rec = devices[current];
    RecordKind kind;
    if (marker(l.text, kind)) {
      rec.records.push_back({kind, rec.records.empty() ? 0 : rec.records.back().time_ns, {}});
      continue;
    }
    if (l.text.empty() || l.text[0] == '#') continue;
    if (l.text.size() < 2 || l.text[1] != ':') {
      if (l.last_unterminated) { rec.truncated = true; break; }
      fail(origin, l.number, "expected a 'X: ...' record");
    }
    auto w = words(l.text.substr(2));
    try {
      switch (l.text[0]) {
        case 'D': {
          std::size_t n = parse_count(w.empty() ? "" : w[0], origin, l.number);
          if (n > 64) fail(origin, l.number, "device index " + std::to_string(n) + " too large");
          if (devices.size() <= n) devices.resize(n + 1);
          current = n;
          break;
        }
        case 'R': {
          if (w.empty()) fail(origin, l.number, "R: needs a length and the descriptor bytes");
          rec.descriptor = parse_byte_list(w, 1, parse_count(w[0], origin, l.number), origin, l.number);
          break;
        }
        case 'N': rec.identity.name = l.text.size() > 3 ? l.text.substr(3) : ""; break;
        case 'P': rec.identity.path = l.text.size() > 3 ? l.text.substr(3) : ""; break;
        case 'I': {
          std::uint32_t bus, vid, pid;
          if (w.size() != 3 || !parse_hex(w[0], bus) || !parse_hex(w[1], vid) || !parse_hex(w[2], pid) || vid > 0xffff ||
              pid > 0xffff)
            fail(origin, l.number, "I: needs 'bus vid pid' in hex");
          rec.identity.bus = std::uint16_t(bus);
          rec.identity.vid = std::uint16_t(vid);
          rec.identity.pid = std::uint16_t(pid);
          break;
        }
        case 'E': {
          std::int64_t t;
          if (w.size() < 2 || !parse_time(w[0], t)) fail(origin, l.number, "E: needs 'sec.usec len bytes...'");
          rec.records.push_back({RecordKind::Data, t, parse_byte_list(w, 2, parse_count(w[1], origin, l.number), origin, l.number)});
          break;
        }
        default: break;  // other record types of newer hid-recorder versions: not needed for replay
      }
    } catch (const InputError&) {
      if (l.last_unterminated) { rec.truncated = true; break; }
      throw;
    }
  }
  for (std::size_t i = 0; i < devices.size(); ++i)
    if (devices[i].descriptor.empty() && !devices[i].records.empty())
      throw InputError(origin + ": device " + std::to_string(i) + " has events but no R: descriptor line");
  std::vector<HidRecording> out;
  for (auto& d : devices)
    if (!d.descriptor.empty()) out.push_back(std::move(d));
  if (out.empty()) throw InputError(origin + ": no R: descriptor line");
  return out;
}

EvdevRecording parse_evemu_recording(const std::string& text, const std::string& origin) {
  bool truncated;
  EvdevRecording rec;
  for (const Line& l : split_lines(text, truncated)) {
    RecordKind kind;
    if (marker(l.text, kind)) {
      rec.records.push_back({kind, {0, 0, 0, rec.records.empty() ? 0 : rec.records.back().event.time_ns}});
      continue;
    }
    if (l.text.empty() || l.text[0] == '#') continue;
    if (l.text.size() < 2 || l.text[1] != ':') {
      if (l.last_unterminated) { rec.truncated = true; break; }
      fail(origin, l.number, "expected a 'X: ...' record");
    }
    auto w = words(strip_comment(l.text.substr(2)));
    bool ok = true;
    switch (l.text[0]) {
      case 'N': rec.identity.name = l.text.size() > 3 ? l.text.substr(3) : ""; break;
      case 'I': {
        std::uint32_t bus, vid, pid;
        ok = w.size() >= 3 && parse_hex(w[0], bus) && parse_hex(w[1], vid) && parse_hex(w[2], pid) && vid <= 0xffff && pid <= 0xffff;
        if (ok) {
          rec.identity.bus = std::uint16_t(bus);
          rec.identity.vid = std::uint16_t(vid);
          rec.identity.pid = std::uint16_t(pid);
        }
        break;
      }
      case 'A': {
        std::uint32_t code;
        ok = w.size() >= 3 && parse_hex(w[0], code) && code < 0x40;
        if (ok) {
          try {
            rec.abs[std::uint16_t(code)] = {std::stoi(w[1]), std::stoi(w[2])};
          } catch (const std::exception&) { ok = false; }
        }
        break;
      }
      case 'E': {
        std::uint32_t type, code;
        std::int64_t t;
        ok = w.size() == 4 && parse_time(w[0], t) && parse_hex(w[1], type) && parse_hex(w[2], code) && type <= 0xffff &&
             code <= 0xffff;
        long value = 0;
        if (ok) {
          char* end = nullptr;
          value = std::strtol(w[3].c_str(), &end, 10);
          ok = *end == 0 && value >= INT32_MIN && value <= INT32_MAX;
        }
        if (ok) rec.records.push_back({RecordKind::Data, {std::uint16_t(type), std::uint16_t(code), std::int32_t(value), t}});
        break;
      }
      default: break;  // P:, B:, L:, S: describe the device for uinput re-creation: not needed here
    }
    if (!ok) {
      if (l.last_unterminated) { rec.truncated = true; break; }
      fail(origin, l.number, "malformed '" + l.text.substr(0, 2) + "' line");
    }
  }
  return rec;
}

GpioRecording parse_gpio_recording(const std::string& text, const std::string& origin) {
  bool truncated;
  GpioRecording rec;
  for (const Line& l : split_lines(text, truncated)) {
    RecordKind kind;
    if (marker(l.text, kind)) {
      rec.records.push_back({kind, rec.records.empty() ? 0 : rec.records.back().time_ns, 0, 0});
      continue;
    }
    if (l.text.empty() || l.text[0] == '#') continue;
    auto w = words(strip_comment(l.text.size() > 2 ? l.text.substr(2) : ""));
    bool ok = l.text.size() >= 2 && l.text[1] == ':';
    if (ok) switch (l.text[0]) {
        case 'N': rec.device_name = l.text.size() > 3 ? l.text.substr(3) : ""; break;
        case 'L':
          ok = w.size() == 2 && (w[0] == "0" || w[0] == "1") && (w[1] == "0" || w[1] == "1");
          if (ok) {
            std::size_t i = std::size_t(w[0][0] - '0');
            if (rec.initial_levels.size() <= i) rec.initial_levels.resize(i + 1, 1);
            rec.initial_levels[i] = w[1][0] - '0';
          }
          break;
        case 'E': {
          std::int64_t t;
          ok = w.size() == 3 && parse_time(w[0], t) && (w[1] == "0" || w[1] == "1") && (w[2] == "0" || w[2] == "1");
          if (ok) rec.records.push_back({RecordKind::Data, t, w[1][0] - '0', w[2][0] - '0'});
          break;
        }
        default: ok = false;
      }
    if (!ok) {
      if (l.last_unterminated) { rec.truncated = true; break; }
      fail(origin, l.number, "malformed line '" + l.text + "' (expected N:, L: <index 0|1> <level>, or E: <time> <index> <level>)");
    }
  }
  if (rec.device_name.empty()) throw InputError(origin + ": no 'N: <device name>' line");
  return rec;
}

std::string hid_recording_header(const DeviceIdentity& id, const std::vector<std::uint8_t>& descriptor) {
  std::ostringstream s;
  s << "# focusdvr-input-monitor --record (hid-recorder format)\n";
  s << "D: 0\nR: " << descriptor.size();
  char buf[8];
  for (std::uint8_t b : descriptor) {
    std::snprintf(buf, sizeof buf, " %02x", b);
    s << buf;
  }
  s << "\nN: " << id.name << "\nP: " << id.path << "\n";
  std::snprintf(buf, sizeof buf, "%x", id.bus);
  s << "I: " << buf;
  char ids[16];
  std::snprintf(ids, sizeof ids, " %04x %04x", id.vid, id.pid);
  s << ids << "\n";
  return s.str();
}

std::string hid_recording_event(std::int64_t time_ns, const std::uint8_t* bytes, std::size_t size) {
  char head[64];
  std::snprintf(head, sizeof head, "E: %06" PRId64 ".%06" PRId64 " %zu", time_ns / 1'000'000'000, (time_ns % 1'000'000'000) / 1000, size);
  std::string s = head;
  char buf[4];
  for (std::size_t i = 0; i < size; ++i) {
    std::snprintf(buf, sizeof buf, " %02x", bytes[i]);
    s += buf;
  }
  return s + "\n";
}

std::string evemu_recording_header(const DeviceIdentity& id, const std::map<std::uint16_t, EvdevAbsRange>& abs) {
  std::ostringstream s;
  char buf[64];
  s << "# EVEMU 1.3\n# written by focusdvr-input-monitor\nN: " << id.name << "\n";
  std::snprintf(buf, sizeof buf, "I: %04x %04x %04x 0000\n", id.bus, id.vid, id.pid);
  s << buf;
  for (const auto& [code, r] : abs) {
    std::snprintf(buf, sizeof buf, "A: %02x %d %d 0 0 0\n", code, r.min, r.max);
    s << buf;
  }
  return s.str();
}

std::string evemu_recording_event(const EvdevEvent& e) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "E: %" PRId64 ".%06" PRId64 " %04x %04x %04d\n", e.time_ns / 1'000'000'000,
                (e.time_ns % 1'000'000'000) / 1000, e.type, e.code, e.value);
  return buf;
}

std::string gpio_recording_header(const std::string& device_name, const std::vector<int>& initial) {
  std::string s = "# focusdvr-gpio-edges 1\nN: " + device_name + "\n";
  for (std::size_t i = 0; i < initial.size(); ++i) s += "L: " + std::to_string(i) + " " + std::to_string(initial[i] != 0) + "\n";
  return s;
}

std::string gpio_recording_event(std::int64_t time_ns, int line, int level) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "E: %" PRId64 ".%09" PRId64 " %d %d\n", time_ns / 1'000'000'000, time_ns % 1'000'000'000,
                line, level != 0);
  return buf;
}

}  // namespace fdvr
