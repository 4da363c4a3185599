// The kiosk's main loop, one data flow per frame:
//   controls (keyboard/mouse, input hub, script, demo) -> ControlRegistry -> KioskView -> Scene ->
//   RenderParams -> Renderer -> GlPresenter (+ HUD) -> Display::present
// While the controls move, AdaptiveQuality picks the internal resolution and step; when still, frames
// accumulate (progressive refinement) up to the refine count, then the loop blocks on input with no GPU work.
#pragma once

#include <cstdint>
#include <string>
#include <functional>
#include <vector>

#include "kiosk_config.h"

namespace fdvr {

struct KioskOptions {
  KioskConfig config;
  std::string config_path;             // for SIGHUP reloads; empty: none
  // The command line's settings (--scene, --display, --backend, --state-file, --size, ...), applied over the
  // config file at start and again over each reloaded one, so a SIGHUP never drops them.
  std::function<void(KioskConfig&)> command_line;
  std::vector<std::string> scene_overrides;  // --set dotted.key=value
  std::string script_path;
  std::vector<std::string> replay_paths;
  std::string dump_state_path;         // JSON of the final controls and timings
  std::string frames_out_dir;          // every presented frame's rendered image (no HUD)
  std::string screenshot_path;         // the final framebuffer, HUD included (asked for explicitly)
  std::string study_path;              // study mode hook
  std::string present = "auto";        // auto | zero-copy | upload (frame_transfer.h)
  long max_frames = 0;                 // 0: no limit
  bool keep_running = false;           // headless: do not exit after converging
  bool display_given = false;          // --display was on the command line
  std::string study_reader;            // --reader: pseudonymous reader ID (empty: asked on screen)
  bool study_author = false;           // --author: study author mode (app/kiosk/study_mode.h)
  std::string browser = "list";        // --browser: with a store, start on the list | viewer | off
};

// Returns the process exit code.
int run_kiosk(const KioskOptions& options);

}  // namespace fdvr
