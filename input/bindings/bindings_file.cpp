#include "input/bindings/bindings_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "input/bindings/control_names.h"
#include "input/hid/shuttle.h"
#include "input/hid/spacemouse.h"
#include "platform/error.h"

namespace fdvr {

const char* to_string(DriverKind d) {
  switch (d) {
    case DriverKind::SpaceMouse: return "spacemouse";
    case DriverKind::Shuttle: return "shuttle";
    case DriverKind::Radial: return "radial";
    case DriverKind::Hid: return "hid";
    case DriverKind::Evdev: return "evdev";
    case DriverKind::GpioEncoder: return "gpio-encoder";
    case DriverKind::GpioButton: return "gpio-button";
  }
  return "?";
}

const char* to_string(BindMode m) {
  switch (m) {
    case BindMode::Relative: return "relative";
    case BindMode::Rate: return "rate";
    case BindMode::Absolute: return "absolute";
    case BindMode::Trigger: return "trigger";
    case BindMode::Hold: return "hold";
    case BindMode::Step: return "step";
    case BindMode::Layer: return "layer";
  }
  return "?";
}

namespace {

// Reads one TOML table, remembering which keys were used so leftovers (typos) can be reported.
class Reader {
 public:
  Reader(const toml::table& table, std::string path, const std::string& origin)
      : table_(table), path_(std::move(path)), origin_(origin) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(origin_ + ": " + key_path(key) + ": " + what);
  }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const toml::node* get(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }

  std::string string(const std::string& key, const std::string& fallback, bool required = false) {
    const toml::node* n = get(key);
    if (!n) {
      if (required) fail(key, "missing (a string is required)");
      return fallback;
    }
    if (auto v = n->value<std::string>()) return *v;
    fail(key, "must be a string");
  }
  bool boolean(const std::string& key, bool fallback) {
    const toml::node* n = get(key);
    if (!n) return fallback;
    if (auto v = n->value_exact<bool>()) return *v;
    fail(key, "must be true or false");
  }
  double number(const std::string& key, double fallback, double lo, double hi, bool hi_open = false) {
    const toml::node* n = get(key);
    if (!n) return fallback;
    std::optional<double> v = n->is_integer() ? std::optional<double>(double(*n->value<std::int64_t>())) : n->value_exact<double>();
    if (!v) fail(key, "must be a number");
    if (!std::isfinite(*v) || *v < lo || (hi_open ? *v >= hi : *v > hi)) {
      std::ostringstream s;
      s << *v << " is outside [" << lo << ", " << hi << (hi_open ? ")" : "]");
      fail(key, s.str());
    }
    return *v;
  }
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (!n) return fallback;
    auto v = n->value_exact<std::int64_t>();
    if (!v) fail(key, "must be an integer");
    if (*v < lo || *v > hi) fail(key, std::to_string(*v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }
  std::vector<std::string> strings(const std::string& key) {
    std::vector<std::string> list;
    const toml::node* n = get(key);
    if (!n) return list;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of strings");
    for (const toml::node& e : *a) {
      auto s = e.value<std::string>();
      if (!s) fail(key, "must be an array of strings");
      list.push_back(*s);
    }
    return list;
  }
  const toml::table* table(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(key, "must be a table");
    return n->as_table();
  }
  const toml::array* array_of_tables(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return nullptr;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) fail(key, "must be an array of tables ([[" + key_path(key) + "]])");
    return a;
  }
  // Call after reading: any key not asked for is a mistake.
  void finish() const {
    for (const auto& [k, v] : table_)
      if (!used_.count(std::string(k.str()))) fail(std::string(k.str()), "unknown key");
  }
  const std::string& path() const { return path_; }

 private:
  const toml::table& table_;
  std::string path_;
  const std::string& origin_;
  std::set<std::string> used_;
};

DriverKind parse_driver(Reader& r) {
  std::string d = r.string("driver", "", true);
  static const std::pair<const char*, DriverKind> table[] = {
      {"spacemouse", DriverKind::SpaceMouse}, {"shuttle", DriverKind::Shuttle}, {"radial", DriverKind::Radial},
      {"hid", DriverKind::Hid}, {"evdev", DriverKind::Evdev}, {"gpio-encoder", DriverKind::GpioEncoder},
      {"gpio-button", DriverKind::GpioButton}};
  for (auto& [name, kind] : table)
    if (d == name) return kind;
  r.fail("driver", "unknown driver '" + d + "' (spacemouse, shuttle, radial, hid, evdev, gpio-encoder, gpio-button)");
}

GpioLineRef parse_line(Reader& r, const std::string& key, const std::string& chip) {
  GpioLineRef ref;
  ref.chip = chip;
  const toml::node* n = r.get(key);
  if (!n) r.fail(key, "missing (a line offset or a line name is required)");
  if (auto off = n->value_exact<std::int64_t>()) {
    if (*off < 0 || *off > 1023) r.fail(key, "line offset " + std::to_string(*off) + " is outside [0, 1023]");
    ref.offset = int(*off);
  } else if (auto name = n->value<std::string>()) {
    ref.name = *name;
  } else {
    r.fail(key, "must be a line offset (integer) or a line name (string)");
  }
  return ref;
}

BindingConfig parse_binding(Reader& r) {
  BindingConfig b;
  b.input = r.string("input", "", true);
  std::string mode = r.string("mode", "");
  static const std::pair<const char*, BindMode> modes[] = {
      {"relative", BindMode::Relative}, {"rate", BindMode::Rate}, {"absolute", BindMode::Absolute},
      {"trigger", BindMode::Trigger},   {"hold", BindMode::Hold}, {"step", BindMode::Step},
      {"layer", BindMode::Layer}};
  bool found = mode.empty();
  for (auto& [name, m] : modes)
    if (mode == name) { b.mode = m; found = true; }
  if (!found) r.fail("mode", "unknown mode '" + mode + "' (relative, rate, absolute, trigger, hold, step, layer)");
  if (b.mode == BindMode::Layer) {  // switches the device's layer: no control of the kiosk's
    if (r.get("control")) r.fail("control", "a mode = \"layer\" binding switches the device's layer and takes no control");
  } else {
    b.control = r.string("control", "", true);
    if (!is_known_control(b.control)) r.fail("control", "unknown control '" + b.control + "' (see config/controls.md)");
  }
  b.layer = r.string("layer", "");
  b.sensitivity = r.number("sensitivity", 1.0, -1e9, 1e9);
  b.deadzone = r.number("deadzone", 0.0, 0.0, 1.0, true);
  std::string curve = r.string("curve", "linear");
  if (curve == "linear") b.curve = Curve::Linear;
  else if (curve == "power") b.curve = Curve::Power;
  else r.fail("curve", "unknown curve '" + curve + "' (linear, power)");
  b.exponent = r.number("exponent", 2.0, 0.1, 10.0);
  b.invert = r.boolean("invert", false);
  b.acceleration = r.number("acceleration", 0.0, 0.0, 100.0);
  b.max_gain = r.number("max_gain", 8.0, 1.0, 1000.0);
  b.dominant = r.boolean("dominant", true);
  if (const toml::node* n = r.get("range")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
      r.fail("range", "must be [low, high] (two numbers)");
    b.range_lo = (*a)[0].value<double>().value();
    b.range_hi = (*a)[1].value<double>().value();
  } else if (b.mode == BindMode::Absolute) {
    r.fail("range", "missing: an absolute binding needs range = [low, high] in the control's units");
  }
  r.finish();
  return b;
}

DeviceConfig parse_device(Reader& r, const std::string& origin) {
  DeviceConfig d;
  d.origin = origin + " " + r.path();
  d.file = origin;
  d.driver = parse_driver(r);
  d.name = r.string("name", to_string(d.driver));
  d.grab = r.boolean("grab", true);
  d.led = r.boolean("led", true);
  d.dominant_axis = r.boolean("dominant_axis", false);

  if (const toml::table* m = r.table("match")) {
    Reader mr(*m, r.key_path("match"), origin);
    if (mr.get("vid")) d.match.vid = std::uint16_t(mr.integer("vid", 0, 0, 0xffff));
    if (mr.get("pid")) d.match.pid = std::uint16_t(mr.integer("pid", 0, 0, 0xffff));
    d.match.name_contains = mr.string("name", "");
    mr.finish();
  }
  bool has_match = d.match.vid || d.match.pid || !d.match.name_contains.empty();
  if (!has_match && (d.driver == DriverKind::Hid || d.driver == DriverKind::Radial || d.driver == DriverKind::Evdev))
    r.fail("match", "missing: driver '" + std::string(to_string(d.driver)) + "' needs match.vid/pid or match.name");

  if (const toml::table* h = r.table("hid")) {
    Reader hr(*h, r.key_path("hid"), origin);
    if (const toml::table* ren = hr.table("rename")) {
      for (const auto& [k, v] : *ren) {
        auto s = v.value<std::string>();
        if (!s) hr.fail("rename." + std::string(k.str()), "must be a string");
        d.hid.rename[std::string(k.str())] = *s;
      }
    }
    for (auto& s : hr.strings("relative")) d.hid.force_relative.insert(s);
    for (auto& s : hr.strings("absolute")) d.hid.force_absolute.insert(s);
    for (auto& s : hr.strings("counters")) d.hid.counters.insert(s);
    d.hid.physical_units = hr.boolean("physical_units", d.driver == DriverKind::Radial);
    hr.finish();
  }

  if (is_gpio(d.driver)) {
    const toml::table* g = r.table("gpio");
    if (!g) r.fail("gpio", "missing: GPIO drivers need a [device.gpio] table with chip and lines");
    Reader gr(*g, r.key_path("gpio"), origin);
    std::string chip = gr.string("chip", "", true);
    d.gpio.encoder = d.driver == DriverKind::GpioEncoder;
    if (d.gpio.encoder) {
      d.gpio.lines = {parse_line(gr, "a", chip), parse_line(gr, "b", chip)};
      d.gpio.active_low = gr.boolean("active_low", false);
      int steps = int(gr.integer("transitions_per_detent", 4, 1, 4));
      if (steps == 3) gr.fail("transitions_per_detent", "3 is not a valid step mode (1, 2 or 4)");
      d.gpio.quadrature.transitions_per_detent = steps;
      d.gpio.quadrature.rest_state = int(gr.integer("rest_state", 3, 0, 3));
      d.gpio.quadrature.invert = gr.boolean("invert", false);
    } else {
      d.gpio.lines = {parse_line(gr, "line", chip)};
      d.gpio.active_low = gr.boolean("active_low", true);
      d.gpio.debounce_ns = std::int64_t(gr.number("debounce_ms", 10.0, 0.0, 1000.0) * 1e6);
    }
    d.gpio.bias = gr.string("bias", "as-is");
    if (d.gpio.bias != "as-is" && d.gpio.bias != "disable" && d.gpio.bias != "pull-up" && d.gpio.bias != "pull-down")
      gr.fail("bias", "unknown bias '" + d.gpio.bias + "' (as-is, disable, pull-up, pull-down)");
    gr.finish();
  }

  d.layers = r.strings("layers");
  for (std::size_t i = 0; i < d.layers.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (d.layers[i] == d.layers[j]) r.fail("layers", "layer '" + d.layers[i] + "' is named twice");
  if (const toml::array* binds = r.array_of_tables("bind")) {
    for (std::size_t i = 0; i < binds->size(); ++i) {
      Reader br(*(*binds)[i].as_table(), r.key_path("bind[" + std::to_string(i) + "]"), origin);
      d.bindings.push_back(parse_binding(br));
      const BindingConfig& b = d.bindings.back();
      if (!b.layer.empty() && std::find(d.layers.begin(), d.layers.end(), b.layer) == d.layers.end())
        br.fail("layer", "unknown layer '" + b.layer + "' (the device's layers = [...] must name it)");
      if (b.mode == BindMode::Layer && d.layers.size() < 2)
        br.fail("mode", "a layer switch needs at least two layers in the device's layers = [...]");
    }
  }
  r.finish();
  return d;
}

}  // namespace

bool DeviceConfig::matches(const DeviceIdentity& id) const {
  if (match.vid && *match.vid != id.vid) return false;
  if (match.pid && *match.pid != id.pid) return false;
  if (!match.name_contains.empty() && id.name.find(match.name_contains) == std::string::npos) return false;
  if (match.vid || match.pid || !match.name_contains.empty()) return true;
  // No explicit match: the driver's own table decides.
  switch (driver) {
    case DriverKind::SpaceMouse: return is_3dconnexion_6dof(id.vid, id.pid);
    case DriverKind::Shuttle: { ShuttleModel m; return contour_shuttle_model(id.vid, id.pid, m); }
    default: return false;
  }
}

BindingsConfig parse_bindings(std::string_view text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(s.str());
  }
  BindingsConfig config;
  Reader r(root, "", origin);
  if (const toml::array* devices = r.array_of_tables("device")) {
    for (std::size_t i = 0; i < devices->size(); ++i) {
      Reader dr(*(*devices)[i].as_table(), "device[" + std::to_string(i) + "]", origin);
      config.devices.push_back(parse_device(dr, origin));
    }
  }
  r.get("version");  // optional format version marker
  r.finish();
  if (config.devices.empty()) throw InputError(origin + ": no [[device]] tables");
  return config;
}

BindingsConfig load_bindings_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open bindings file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_bindings(text.str(), path);
}

}  // namespace fdvr
