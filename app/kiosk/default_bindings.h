// Which bindings files the kiosk loads. With none configured (`scene.bindings` absent, "" or []), every shipped
// file for a device one plugs in applies: 3D mice (every 3Dconnexion 6-DOF model), Contour ShuttleXpress and
// ShuttlePRO, Griffin PowerMate, Surface-Dial-style dials and USB foot pedals, so each works at once on a
// default kiosk. Those files are compiled in (config/bindings/, embedded at build time), so no config folder
// is needed at run time. Not in the default set: gpio_knobs.toml (wired to a Jetson header: it only makes sense
// where that wiring exists) and knob_box_example.toml (a template). A configured list may name "shipped" to
// mean the default set, e.g. bindings = ["shipped", "/etc/focusdvr/knob_box.toml"].
#pragma once

#include <string>
#include <vector>

namespace fdvr {

struct BindingsSource {
  std::string origin;  // file name, or "shuttle.toml (built in)"
  std::string text;    // the TOML text of a built-in file; empty: read `origin` from disk
};

// The shipped default set, in the order the kiosk loads it.
const std::vector<std::string>& shipped_bindings_names();
// What `scene.bindings` resolves to (see above).
std::vector<BindingsSource> kiosk_bindings(const std::vector<std::string>& configured);

}  // namespace fdvr
