#include "binding_help.h"

#include <cmath>
#include <cstdio>

#include "controls.h"

namespace fdvr {

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// "mm" -> " mm"; dimensionless controls get no unit; "level" reads better as "level(s)".
std::string with_units(double v, const ControlSpec* spec) {
  if (!spec || spec->units.empty()) return number(v);
  const std::string& u = spec->units;
  if (u == "level") return number(v) + (v == 1 ? " level" : " levels");
  if (u == "log2") return number(v) + " zoom steps";  // a step doubles the size (controls.h: camera.zoom)
  return number(v) + " " + u;
}

// Where a control acts when not in the free view: the browser's and the study's own controls.
std::string context(const std::string& control) {
  if (control.rfind("browser.", 0) == 0) return " (in the study browser)";
  if (control.rfind("study.", 0) == 0) return " (reader study)";
  return "";
}

std::string describe(const BindingConfig& b, const ControlSpec* spec) {
  const std::string name = control_words(b.control);
  switch (b.mode) {
    case BindMode::Relative: {
      std::string s = name + ", " + with_units(std::fabs(b.sensitivity), spec) + " per step";
      if (b.sensitivity < 0) s += ", reversed";
      if (b.acceleration > 0) s += ", faster when turned fast";
      return s;
    }
    case BindMode::Rate:  // a negative rate is the file's way of reversing the axis
      return name + ", up to " + with_units(std::fabs(b.sensitivity), spec) + "/s at full deflection" +
             (b.sensitivity < 0 ? ", reversed" : "");
    case BindMode::Absolute:
      return name + " from " + with_units(b.range_lo, spec) + " to " + with_units(b.range_hi, spec);
    case BindMode::Step:
      return name + " " + (b.sensitivity >= 0 ? "+" : "") + with_units(b.sensitivity, spec) + " per press";
    case BindMode::Hold:
      return name + " while held";
    case BindMode::Trigger:
      if (spec && spec->kind == ControlKind::Toggle) return name + " on / off";
      if (spec && spec->kind == ControlKind::Index) return "next " + name;
      return spec && !spec->help.empty() ? name + ": " + spec->help : name;
    case BindMode::Layer:
      return "next mode";
  }
  return name;
}

}  // namespace

std::string control_words(const std::string& control) {
  std::string s = control;
  for (char& c : s)
    if (c == '_' || c == '.') c = ' ';
  return s;
}

std::vector<BindingHelpRow> describe_bindings(const DeviceConfig& device, const ControlRegistry& controls,
                                              const std::string& layer) {
  std::vector<BindingHelpRow> rows;
  for (const BindingConfig& b : device.bindings) {
    std::string what = describe(b, controls.find(b.control));
    if (b.mode == BindMode::Layer && !device.layers.empty()) {
      what += " (";
      for (size_t i = 0; i < device.layers.size(); ++i) what += (i ? ", " : "") + device.layers[i];
      what += ")";
    } else {
      what += context(b.control);
    }
    if (b.invert) what += ", reversed";
    if (!b.layer.empty()) what += " [" + b.layer + " mode]";
    rows.push_back({b.input, what, b.layer.empty() || b.layer == layer});
  }
  return rows;
}

}  // namespace fdvr
