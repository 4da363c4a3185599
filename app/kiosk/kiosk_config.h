// The kiosk's TOML configuration (config/kiosk/kiosk.toml documents every key). Validated at start and on
// SIGHUP with app/scene's strict TomlReader: an unknown or out-of-range key is an InputError naming it.
#pragma once

#include <string>
#include <vector>

#include "platform/display/display.h"
#include "rocking.h"

namespace fdvr {

// Where studies come from (config/kiosk/kiosk.toml [store], [dicom], [pacs], [import]); used by the kiosk and by
// focusdvr-dicom. The networking itself is platform/dicomnet, the store platform/store.
struct IntakeConfig {
  // [store]
  std::string store_folder;        // the study store; "" = no store (no intake)
  double settle_s = 10;            // a series is ready this long after its last instance
  double quota_mb = 0;             // 0 = no quota
  double keep_free_mb = 64;        // refuse (after purging) what would leave less free on the disk
  // [dicom]: our storage SCP
  bool listen = false;             // run the SCP (the kiosk; focusdvr-dicom listen runs it regardless)
  std::string ae_title = "FOCUSDVR";
  int port = 11112;
  std::vector<std::string> allowed_calling_aes;  // "*" = any; empty = none
  std::vector<std::string> transfer_syntaxes;    // names; empty in the file = the default (all lossless)
  double timeout_s = 30;
  // [pacs]: the archive to query and retrieve from
  std::string pacs_ae_title;       // "" = none configured
  std::string pacs_host = "127.0.0.1";
  int pacs_port = 104;
  // [import]
  std::string watch_folder;        // an inotify-watched drop folder; "" = none
};

struct KioskConfig {
  std::string origin = "<defaults>";
  // [display]
  std::string display = "auto";  // auto | kms | window | headless
  DisplayOptions display_options;
  // [scene]
  std::string scene_path;         // empty: the built-in phantom
  std::vector<std::string> bindings_paths;  // bindings files (hardware controls); empty: the shipped set
                                            // (default_bindings.h); "shipped" names that set in a list
  bool live_input = true;         // open hardware devices (hub) in window and KMS modes
  // [render]
  std::string backend = "auto";   // auto (cuda if present, else cpu) | cpu | cuda
  double target_frame_ms = 33.0;  // adaptive quality target while the controls move
  double min_scale = 0.25;        // smallest internal resolution scale
  double max_step_factor = 4.0;   // largest ray-step multiplier while moving
  int refine_frames = 32;         // progressive frames of a still view (at least the scene's quality.frames)
  double settle_ms = 120;         // how long after the last change the view counts as still
  // [idle]
  double wait_timeout_ms = 500;   // longest idle block before housekeeping (watchdog, timers)
  double demo_after_min = 0;      // hands-free demo after this many idle minutes; 0 = off
  std::string demo_script;        // control script played (looped) in demo mode
  // [state]
  std::string state_file;         // last view and lens; empty: nothing is restored
  double state_debounce_ms = 500;
  // [hud]
  bool hud_visible = true;
  double hud_font_px = 26;
  std::string hud_font;           // a TTF file; empty: DejaVu Sans if installed, else ImGui's built-in font
  // [focus]
  double sweep_rate_hz = 0.25;
  double sweep_band_mm = 0;       // 0: half the volume's depth range
  double pick_threshold = 0.3;    // accumulated opacity that counts as "the first significant opacity"
  // [rocking]
  RockSettings rock;              // motion parallax: amplitude, period, axis, poses K, idle start (rocking.h)
  // [output]
  std::string snapshot_dir = ".";
  // [privacy]
  bool show_patient = false;      // read the DICOM patient name/ID/study date and show them on the HUD (never
                                  // logged; never in study mode, whose reading is blinded)
  IntakeConfig intake;
};

KioskConfig parse_kiosk_config(const std::string& toml_text, const std::string& origin);
KioskConfig load_kiosk_config(const std::string& path);  // InputError for a missing file or a bad key

}  // namespace fdvr
