#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>

#include "input/bindings/binding_engine.h"
#include "input/bindings/bindings_file.h"
#include "input/bindings/control_names.h"
#include "platform/error.h"
#include "test_util.h"

using namespace fdvr;

namespace {
DeviceConfig one_device(const std::string& binds, const std::string& extra = "") {
  std::string text = "[[device]]\nname = \"dev\"\ndriver = \"spacemouse\"\n" + extra + "\n" + binds;
  return parse_bindings(text, "test.toml").devices.at(0);
}
DeviceEvent abs_event(const std::string& input, double v, std::int64_t t) {
  return {0, input, InputKind::Absolute, v, -350, 350, t};
}
double sum_for(const std::vector<ControlEvent>& out, const std::string& control) {
  double s = 0;
  for (auto& e : out)
    if (e.control == control) s += e.value;
  return s;
}
constexpr std::int64_t kMs = 1'000'000;
}  // namespace

TEST(Bindings, ShapeDeadzoneCurveInvert) {
  BindingConfig b;
  b.deadzone = 0.2;
  EXPECT_EQ(shape_value(b, 0.1), 0.0);
  EXPECT_EQ(shape_value(b, -0.2), 0.0);
  EXPECT_NEAR(shape_value(b, 0.6), 0.5, 1e-12);   // (0.6 - 0.2) / 0.8
  EXPECT_NEAR(shape_value(b, -1.0), -1.0, 1e-12);
  EXPECT_NEAR(shape_value(b, 3.0), 1.0, 1e-12);   // clamped (a SpaceNavigator can exceed 350)
  b.curve = Curve::Power;
  b.exponent = 2;
  EXPECT_NEAR(shape_value(b, -0.6), -0.25, 1e-12);
  b.invert = true;
  EXPECT_NEAR(shape_value(b, -0.6), 0.25, 1e-12);
}

TEST(Bindings, RateHoldsDeflectionAndIntegratesOverTime) {
  DeviceConfig d = one_device("[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\nmode = \"rate\"\nsensitivity = 100\n");
  BindingEngine e(d, "dev");
  std::vector<ControlEvent> out;
  e.advance(0, out);
  e.on_event(abs_event("rz", 175, 0), out);  // half deflection, then no more reports
  e.advance(100 * kMs, out);
  e.advance(200 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.yaw"), 0.5 * 100 * 0.2, 1e-9);  // held: 10 degrees in 0.2 s
  out.clear();
  e.on_event(abs_event("rz", 0, 250 * kMs), out);  // released at 0.25 s
  e.advance(1000 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.yaw"), 0.5 * 100 * 0.05, 1e-9);
  // A long stall is clamped to 250 ms of integration.
  out.clear();
  e.on_event(abs_event("rz", 350, 1000 * kMs), out);
  e.advance(5000 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.yaw"), 100 * 0.25, 1e-9);
}

TEST(Bindings, DominantAxisPassesOnlyTheLargest) {
  std::string binds =
      "[[device.bind]]\ninput = \"rx\"\ncontrol = \"camera.pitch\"\nmode = \"rate\"\nsensitivity = 10\n"
      "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\nmode = \"rate\"\nsensitivity = 10\n";
  DeviceConfig d = one_device(binds, "dominant_axis = true");
  BindingEngine e(d, "dev");
  std::vector<ControlEvent> out;
  e.advance(0, out);
  e.on_event(abs_event("rx", 70, 0), out);    // 0.2
  e.on_event(abs_event("rz", -210, 0), out);  // 0.6: dominant
  e.advance(1000 * kMs / 10, out);
  EXPECT_EQ(sum_for(out, "camera.pitch"), 0.0);
  EXPECT_NEAR(sum_for(out, "camera.yaw"), -0.6 * 10 * 0.1, 1e-9);
  out.clear();
  e.on_event(abs_event("rx", 280, 100 * kMs), out);  // now pitch dominates
  e.advance(200 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.pitch"), 0.8 * 10 * 0.1, 1e-9);
  EXPECT_EQ(sum_for(out, "camera.yaw"), 0.0);
  // Without the filter both pass.
  DeviceConfig free = one_device(binds);
  BindingEngine f(free, "dev");
  out.clear();
  f.advance(0, out);
  f.on_event(abs_event("rx", 70, 0), out);
  f.on_event(abs_event("rz", -210, 0), out);
  f.advance(100 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.pitch"), 0.2 * 10 * 0.1, 1e-9);
}

TEST(Bindings, RelativeAccelerationAndInvert) {
  DeviceConfig d = one_device(
      "[[device.bind]]\ninput = \"jog\"\ncontrol = \"focus_distance\"\nsensitivity = 2\nacceleration = 0.1\n"
      "max_gain = 3\ninvert = true\n");
  BindingEngine e(d, "dev");
  std::vector<ControlEvent> out;
  e.on_event({0, "jog", InputKind::Relative, 1, 0, 0, 0}, out);          // first: gain 1
  e.on_event({0, "jog", InputKind::Relative, 1, 0, 0, 100 * kMs}, out);  // 10 steps/s: gain 2
  e.on_event({0, "jog", InputKind::Relative, 5, 0, 0, 110 * kMs}, out);  // 500 steps/s: capped at 3
  e.on_event({0, "jog", InputKind::Relative, 1, 0, 0, 2000 * kMs}, out); // after a pause: gain 1
  ASSERT_EQ(out.size(), 4u);
  EXPECT_NEAR(out[0].value, -2, 1e-9);
  EXPECT_NEAR(out[1].value, -4, 1e-9);
  EXPECT_NEAR(out[2].value, -30, 1e-9);
  EXPECT_NEAR(out[3].value, -2, 1e-9);
  EXPECT_EQ(out[0].change, ControlChange::Relative);
  EXPECT_EQ(out[0].source, "dev");
}

TEST(Bindings, AbsoluteButtonsAndRelease) {
  DeviceConfig d = one_device(
      "[[device.bind]]\ninput = \"slider\"\ncontrol = \"aperture\"\nmode = \"absolute\"\nrange = [2, 12]\ndeadzone = 0.1\n"
      "[[device.bind]]\ninput = \"button.1\"\ncontrol = \"focus.pick\"\nmode = \"trigger\"\n"
      "[[device.bind]]\ninput = \"button.2\"\ncontrol = \"focus.sweep\"\nmode = \"hold\"\n"
      "[[device.bind]]\ninput = \"button.3\"\ncontrol = \"material.select\"\nmode = \"step\"\nsensitivity = -1\n");
  BindingEngine e(d, "dev");
  std::vector<ControlEvent> out;
  e.on_event({0, "slider", InputKind::Absolute, 55, 0, 100, 0}, out);  // 0.55 -> (0.55-0.1)/0.9 = 0.5 -> 7
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].change, ControlChange::Absolute);
  EXPECT_NEAR(out[0].value, 7.0, 1e-9);
  out.clear();
  e.on_event({0, "button.1", InputKind::Button, 1, 0, 1, 1}, out);
  e.on_event({0, "button.1", InputKind::Button, 0, 0, 1, 2}, out);
  e.on_event({0, "button.2", InputKind::Button, 1, 0, 1, 3}, out);
  e.on_event({0, "button.3", InputKind::Button, 1, 0, 1, 4}, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].change, ControlChange::Trigger);
  EXPECT_EQ(out[1].change, ControlChange::Hold);
  EXPECT_EQ(out[1].value, 1);
  EXPECT_EQ(out[2].value, -1);
  out.clear();
  e.release_all(10, out);  // unplugged while the hold was down: it is released
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].control, "focus.sweep");
  EXPECT_EQ(out[0].value, 0);
  // Unbound inputs and kind mismatches are counted.
  e.on_event({0, "nothing", InputKind::Button, 1, 0, 1, 11}, out);
  e.on_event({0, "button.1", InputKind::Relative, 1, 0, 0, 12}, out);
  EXPECT_EQ(e.unbound_events(), 1u);
  EXPECT_EQ(e.mismatched_events(), 1u);
}

TEST(BindingsFile, ErrorsNameTheKey) {
  auto message = [](const std::string& text) {
    try {
      parse_bindings(text, "bad.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string dev = "[[device]]\ndriver = \"spacemouse\"\n";
  EXPECT_NE(message(dev + "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\ndeadzone = 1.5\n")
                .find("bad.toml: device[0].bind[0].deadzone: 1.5 is outside"), std::string::npos);
  EXPECT_NE(message(dev + "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaww\"\n").find("device[0].bind[0].control"),
            std::string::npos);
  EXPECT_NE(message(dev + "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\nmode = \"fast\"\n").find("mode"),
            std::string::npos);
  EXPECT_NE(message(dev + "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\nsensitivty = 2\n")
                .find("device[0].bind[0].sensitivty: unknown key"), std::string::npos);
  EXPECT_NE(message("[[device]]\ndriver = \"teleport\"\n").find("device[0].driver"), std::string::npos);
  EXPECT_NE(message("[[device]]\ndriver = \"hid\"\n").find("device[0].match"), std::string::npos);
  EXPECT_NE(message("[[device]]\ndriver = \"gpio-encoder\"\n[device.gpio]\nchip = \"gpiochip0\"\na = 3\n").find("device[0].gpio.b"),
            std::string::npos);
  EXPECT_NE(message("[[device]]\ndriver = \"hid\"\nmatch = { vid = 70000 }\n").find("device[0].match.vid"), std::string::npos);
  EXPECT_NE(message(dev + "[[device.bind]]\ninput = \"s\"\ncontrol = \"aperture\"\nmode = \"absolute\"\n").find("range"),
            std::string::npos);
  EXPECT_NE(message("[[device]\n").find("bad.toml:1:"), std::string::npos);  // syntax error with position
  EXPECT_NE(message("").find("no [[device]]"), std::string::npos);
  EXPECT_THROW(load_bindings_file("/nonexistent/bindings.toml"), InputError);
}

TEST(BindingsFile, ShippedDefaultsLoad) {
  for (const char* f : {"spacemouse.toml", "shuttle.toml", "powermate.toml", "surface_dial.toml", "foot_pedal.toml",
                        "gpio_knobs.toml", "knob_box_example.toml"}) {
    SCOPED_TRACE(f);
    BindingsConfig c = load_bindings_file(test::shipped_bindings(f));
    ASSERT_FALSE(c.devices.empty());
    for (auto& d : c.devices) EXPECT_FALSE(d.bindings.empty());
  }
  BindingsConfig gpio = load_bindings_file(test::shipped_bindings("gpio_knobs.toml"));
  EXPECT_EQ(gpio.devices[0].gpio.lines[0].offset, 105);
  EXPECT_EQ(gpio.devices[2].gpio.debounce_ns, 20'000'000);
  // The brief's defaults: 3D mouse buttons pick focus and cycle FBCC; jog steps blur; shuttle sets aperture.
  BindingsConfig sm = load_bindings_file(test::shipped_bindings("spacemouse.toml"));
  std::set<std::string> controls;
  for (auto& b : sm.devices[0].bindings) controls.insert(b.control);
  for (const char* c : {"camera.yaw", "camera.pitch", "camera.pan_x", "camera.pan_y", "camera.zoom", "focus.pick", "fbcc.mode"})
    EXPECT_TRUE(controls.count(c)) << c;
  DeviceIdentity navigator{3, 0x046d, 0xc626, "3Dconnexion SpaceNavigator", ""};
  EXPECT_TRUE(sm.devices[0].matches(navigator));
}

TEST(BindingsFile, ControlListMatchesControlsDoc) {
  std::ifstream in(std::string(FOCUSDVR_SOURCE_DIR) + "/config/controls.md");
  ASSERT_TRUE(in) << "config/controls.md";
  std::set<std::string> documented;
  std::string line;
  std::regex name("`([a-z_.]+)`");
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    std::string first_cell = line.substr(0, line.find('|', 1));
    for (std::sregex_iterator it(first_cell.begin(), first_cell.end(), name), end; it != end; ++it)
      documented.insert((*it)[1]);
  }
  std::set<std::string> known(known_control_names().begin(), known_control_names().end());
  EXPECT_EQ(known, documented);
}

// Binding layers: the 3D mouse's "view" and "lens" modes. The same tilt orbits in one and tilts the plane of
// focus in the other; switching ends the old layer's deflection at once and never leaks the switching press.
TEST(Bindings, LayersSwitchWhatTheSameInputDrives) {
  DeviceConfig d = one_device(
      "[[device.bind]]\ninput = \"rx\"\nlayer = \"view\"\ncontrol = \"camera.pitch\"\nmode = \"rate\"\nsensitivity = 100\n"
      "[[device.bind]]\ninput = \"rx\"\nlayer = \"lens\"\ncontrol = \"focus.tilt_x\"\nmode = \"rate\"\nsensitivity = 10\n"
      "[[device.bind]]\ninput = \"rz\"\ncontrol = \"camera.yaw\"\nmode = \"rate\"\nsensitivity = 50\n"
      "[[device.bind]]\ninput = \"button.1\"\nlayer = \"lens\"\ncontrol = \"focus.along\"\nmode = \"trigger\"\n"
      "[[device.bind]]\ninput = \"button.2\"\nmode = \"layer\"\n",
      "layers = [\"view\", \"lens\"]");
  BindingEngine e(d, "dev");
  EXPECT_EQ(e.layer(), "view");
  std::vector<ControlEvent> out;
  auto button = [&](const char* b, double v, std::int64_t t) { e.on_event({0, b, InputKind::Button, v, 0, 1, t}, out); };
  e.advance(0, out);
  e.on_event(abs_event("rx", 350, 0), out);  // full tilt, held
  e.on_event(abs_event("rz", 350, 0), out);  // full twist, held, in every layer
  e.advance(100 * kMs, out);
  EXPECT_NEAR(sum_for(out, "camera.pitch"), 10.0, 1e-9);
  EXPECT_EQ(sum_for(out, "focus.tilt_x"), 0.0);
  button("button.1", 1, 110 * kMs);  // no focus.along in view mode
  button("button.1", 0, 120 * kMs);
  out.clear();
  button("button.2", 1, 200 * kMs);  // -> lens: what pitch integrated up to the switch is emitted, then it stops
  EXPECT_EQ(e.layer(), "lens");
  EXPECT_NEAR(sum_for(out, "camera.pitch"), 10.0, 1e-9);
  button("button.2", 0, 210 * kMs);
  out.clear();
  e.advance(400 * kMs, out);  // the cap is still tilted, but the lens binding waits for a report of its own
  EXPECT_EQ(sum_for(out, "camera.pitch"), 0.0);
  EXPECT_EQ(sum_for(out, "focus.tilt_x"), 0.0);
  EXPECT_NEAR(sum_for(out, "camera.yaw"), 50.0 * 0.2, 1e-9);  // the twist kept going through the switch
  out.clear();
  e.on_event(abs_event("rx", 175, 400 * kMs), out);
  e.advance(600 * kMs, out);
  EXPECT_NEAR(sum_for(out, "focus.tilt_x"), 0.5 * 10 * 0.2, 1e-9);
  EXPECT_EQ(sum_for(out, "camera.pitch"), 0.0);
  out.clear();
  button("button.1", 1, 700 * kMs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].control, "focus.along");
  button("button.1", 0, 710 * kMs);
  button("button.2", 1, 800 * kMs);  // back to view
  EXPECT_EQ(e.layer(), "view");
}

TEST(BindingsFile, LayerMistakesNameTheKey) {
  auto fails = [](const std::string& text, const std::string& expect) {
    try {
      parse_bindings(text, "t.toml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  const std::string dev = "[[device]]\ndriver = \"spacemouse\"\n";
  fails(dev + "layers = [\"view\"]\n[[device.bind]]\ninput = \"rx\"\nlayer = \"lens\"\ncontrol = \"camera.yaw\"\n",
        "device[0].bind[0].layer");
  fails(dev + "[[device.bind]]\ninput = \"button.2\"\nmode = \"layer\"\n", "needs at least two layers");
  fails(dev + "layers = [\"a\", \"b\"]\n[[device.bind]]\ninput = \"button.2\"\nmode = \"layer\"\ncontrol = \"reset\"\n",
        "takes no control");
  fails(dev + "layers = [\"a\", \"a\"]\n", "named twice");
  // The shipped 3D mouse file: two modes, the tilts drive the plane of focus in the second.
  BindingsConfig sm = load_bindings_file(test::shipped_bindings("spacemouse.toml"));
  const DeviceConfig& m = sm.devices.at(0);
  ASSERT_EQ(m.layers, (std::vector<std::string>{"view", "lens"}));
  std::set<std::string> lens;
  for (const BindingConfig& b : m.bindings)
    if (b.layer == "lens") lens.insert(b.control);
  EXPECT_TRUE(lens.count("focus.tilt_x") && lens.count("focus.tilt_y") && lens.count("focus.along"));
  BindingsConfig kb = load_bindings_file(test::shipped_bindings("knob_box_example.toml"));
  std::set<std::string> knobs;
  for (const BindingConfig& b : kb.devices.at(0).bindings) knobs.insert(b.control);
  EXPECT_TRUE(knobs.count("focus.tilt_x") && knobs.count("focus.tilt_y"));
}
