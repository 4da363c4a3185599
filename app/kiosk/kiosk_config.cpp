#include "kiosk_config.h"

#include <fstream>
#include <sstream>

#include "app/scene/toml_reader.h"
#include "platform/display/kms_select.h"

namespace fdvr {

namespace {

// Runs `read` over [name] if present, then checks that every key in it was known.
template <class F>
void section(TomlReader& top, const std::string& name, const std::string& origin, F read) {
  if (const toml::table* t = top.table(name)) {
    TomlReader r(*t, name, origin);
    read(r);
    r.finish();
  }
}

}  // namespace

KioskConfig parse_kiosk_config(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << origin << ":" << e.source().begin.line << ": " << e.description();
    throw InputError(s.str());
  }
  KioskConfig c;
  c.origin = origin;
  TomlReader top(root, "", origin);
  section(top, "display", origin, [&](TomlReader& r) {
    c.display = r.choice("mode", c.display, {"auto", "kms", "window", "headless"});
    c.display_options.width = r.integer("width", c.display_options.width, 16, 16384);
    c.display_options.height = r.integer("height", c.display_options.height, 16, 16384);
    c.display_options.fullscreen = r.boolean("fullscreen", c.display_options.fullscreen);
    c.display_options.kms_card = r.string("kms_card", "");
    c.display_options.kms_connector = r.string("kms_connector", "");
    c.display_options.kms_mode = r.string("kms_mode", "preferred");
    try {
      parse_kms_mode(c.display_options.kms_mode);
    } catch (const InputError& e) {
      throw InputError(origin + ": " + e.what());
    }
  });
  section(top, "scene", origin, [&](TomlReader& r) {
    c.scene_path = r.string("path", "");
    c.bindings_path = r.string("bindings", "");
    c.live_input = r.boolean("live_input", c.live_input);
  });
  section(top, "render", origin, [&](TomlReader& r) {
    c.backend = r.choice("backend", c.backend, {"auto", "cpu", "cuda"});
    c.target_frame_ms = r.number("target_frame_ms", c.target_frame_ms, 1, 1000);
    c.min_scale = r.number("min_scale", c.min_scale, 0.05, 1);
    c.max_step_factor = r.number("max_step_factor", c.max_step_factor, 1, 16);
    c.refine_frames = r.integer("refine_frames", c.refine_frames, 1, 65536);
    c.settle_ms = r.number("settle_ms", c.settle_ms, 0, 10000);
  });
  section(top, "idle", origin, [&](TomlReader& r) {
    c.wait_timeout_ms = r.number("wait_timeout_ms", c.wait_timeout_ms, 1, 60000);
    c.demo_after_min = r.number("demo_after_min", c.demo_after_min, 0, 1440);
    c.demo_script = r.string("demo_script", "");
    if (c.demo_after_min > 0 && c.demo_script.empty())
      r.fail("demo_script", "is required when idle.demo_after_min > 0");
  });
  section(top, "state", origin, [&](TomlReader& r) {
    c.state_file = r.string("file", "");
    c.state_debounce_ms = r.number("debounce_ms", c.state_debounce_ms, 0, 60000);
  });
  section(top, "hud", origin, [&](TomlReader& r) {
    c.hud_visible = r.boolean("visible", c.hud_visible);
    c.hud_font_px = r.number("font_px", c.hud_font_px, 8, 96);
    c.hud_font = r.string("font", "");
  });
  section(top, "focus", origin, [&](TomlReader& r) {
    c.sweep_rate_hz = r.number("sweep_rate_hz", c.sweep_rate_hz, 0.01, 10);
    c.sweep_band_mm = r.number("sweep_band_mm", c.sweep_band_mm, 0, 10000);
    c.pick_threshold = r.number("pick_threshold", c.pick_threshold, 0.01, 0.99);
  });
  section(top, "rocking", origin, [&](TomlReader& r) {
    c.rock.amplitude_deg = r.number("amplitude_deg", c.rock.amplitude_deg, 0.5, 15);
    c.rock.period_s = r.number("period_s", c.rock.period_s, 0.5, 20);
    c.rock.axis = r.choice("axis", c.rock.axis ? "horizontal" : "vertical", {"vertical", "horizontal"}) == "horizontal";
    c.rock.poses = r.integer("poses", c.rock.poses, 2, 256);
    c.rock.after_idle_s = r.number("after_idle_s", c.rock.after_idle_s, 0, 86400);
  });
  section(top, "output", origin, [&](TomlReader& r) { c.snapshot_dir = r.string("snapshot_dir", c.snapshot_dir); });
  section(top, "privacy", origin, [&](TomlReader& r) { c.show_patient = r.boolean("show_patient", c.show_patient); });
  top.finish();
  return c;
}

KioskConfig load_kiosk_config(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the kiosk config");
  std::stringstream s;
  s << f.rdbuf();
  return parse_kiosk_config(s.str(), path);
}

}  // namespace fdvr
