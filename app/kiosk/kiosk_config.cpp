#include "kiosk_config.h"

#include <fstream>
#include <sstream>

#include "app/scene/toml_reader.h"
#include "platform/display/kms_select.h"
#include "platform/dicomnet/transfer_syntaxes.h"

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

// An array of strings; `fallback` when the key is absent.
std::vector<std::string> strings(TomlReader& r, const std::string& key, const std::vector<std::string>& fallback) {
  if (!r.has(key)) return fallback;
  const toml::array* a = r.array(key);
  if (!a) r.fail(key, "must be an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    auto v = a->get(i)->value_exact<std::string>();
    if (!v) r.fail(key, "element " + std::to_string(i) + " must be a string");
    out.push_back(*v);
  }
  return out;
}

void read_intake(TomlReader& top, const std::string& origin, IntakeConfig& c) {
  section(top, "store", origin, [&](TomlReader& r) {
    c.store_folder = r.string("folder", c.store_folder);
    c.settle_s = r.number("settle_s", c.settle_s, 0.1, 3600);
    c.quota_mb = r.number("quota_mb", c.quota_mb, 0, 1e9);
    c.keep_free_mb = r.number("keep_free_mb", c.keep_free_mb, 0, 1e7);
  });
  section(top, "dicom", origin, [&](TomlReader& r) {
    c.listen = r.boolean("listen", c.listen);
    c.ae_title = r.string("ae_title", c.ae_title);
    if (!dicomnet::valid_ae_title(c.ae_title))
      r.fail("ae_title", "\"" + c.ae_title + "\" is not an AE title (1 to 16 printable characters, no backslash)");
    c.port = r.integer("port", c.port, 1, 65535);
    c.allowed_calling_aes = strings(r, "allowed_calling_aes", c.allowed_calling_aes);
    for (const std::string& a : c.allowed_calling_aes)
      if (a != "*" && !dicomnet::valid_ae_title(a))
        r.fail("allowed_calling_aes", "\"" + a + "\" is not an AE title (or \"*\" for any)");
    c.transfer_syntaxes = strings(r, "transfer_syntaxes", dicomnet::default_transfer_syntaxes());
    if (c.transfer_syntaxes.empty()) r.fail("transfer_syntaxes", "must name at least one transfer syntax");
    for (const std::string& t : c.transfer_syntaxes)
      if (dicomnet::transfer_syntax_uid(t).empty()) {
        std::string known;
        for (const auto& n : dicomnet::transfer_syntax_names()) known += (known.empty() ? "" : ", ") + std::string(n.name);
        r.fail("transfer_syntaxes", "unknown transfer syntax \"" + t + "\" (known: " + known + ")");
      }
    c.timeout_s = r.number("timeout_s", c.timeout_s, 1, 3600);
    if (c.listen && c.allowed_calling_aes.empty())
      r.fail("allowed_calling_aes", "is empty, so dicom.listen = true would refuse every sender: list the PACS's AE "
                                    "titles (or \"*\" for any)");
  });
  section(top, "pacs", origin, [&](TomlReader& r) {
    c.pacs_ae_title = r.string("ae_title", c.pacs_ae_title);
    if (!c.pacs_ae_title.empty() && !dicomnet::valid_ae_title(c.pacs_ae_title))
      r.fail("ae_title", "\"" + c.pacs_ae_title + "\" is not an AE title");
    c.pacs_host = r.string("host", c.pacs_host);
    if (c.pacs_host.empty()) r.fail("host", "must not be empty");
    c.pacs_port = r.integer("port", c.pacs_port, 1, 65535);
  });
  section(top, "import", origin, [&](TomlReader& r) { c.watch_folder = r.string("watch_folder", c.watch_folder); });
  if (c.transfer_syntaxes.empty()) c.transfer_syntaxes = dicomnet::default_transfer_syntaxes();
  if (c.listen && c.store_folder.empty())
    throw InputError(origin + ": dicom.listen = true needs store.folder (where received studies are kept)");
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
    // One file (a string) or a list of them; "" or [] = the shipped set.
    if (r.is_array("bindings")) {
      const toml::array* a = r.array("bindings");
      for (size_t i = 0; i < a->size(); ++i) {
        const auto* v = (*a)[i].as_string();
        if (!v) r.fail("bindings", "entry " + std::to_string(i) + " is not a string (a bindings file)");
        c.bindings_paths.push_back(v->get());
      }
    } else if (r.has("bindings")) {
      const std::string one = r.string("bindings", "");
      if (!one.empty()) c.bindings_paths.push_back(one);
    }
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
  read_intake(top, origin, c.intake);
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
