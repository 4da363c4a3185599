// focusdvr: the kiosk. With no arguments it shows the built-in phantom in a window when there is a desktop,
// full screen through KMS on a bare console, or headless (renders until converged, writes
// focusdvr-headless.png, exits 0).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "kiosk_app.h"
#include "platform/error.h"
#include "platform/tool_main.h"

namespace {

// A kiosk swaps volumes, images and tables of a megabyte and more for days. glibc's malloc raises its mmap
// threshold each time such a block is freed, after which these blocks come from the heap and fragment it: the
// hour-long soak saw the arena grow ~3 MiB an hour with the live heap flat. A fixed threshold keeps every large
// block in its own mapping, returned to the system when freed.
void keep_large_blocks_out_of_the_heap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
}

int run(int argc, char** argv) {
  keep_large_blocks_out_of_the_heap();
  CLI::App app{"focusdvr: real-time CT volume rendering with depth of field, driven by physical controls"};
  fdvr::KioskOptions o;
  std::string config, scene, display, backend, state_file, snapshot_dir, size;
  bool no_hud = false;
  app.add_option("--config", config, "kiosk config (TOML, see config/kiosk/kiosk.toml)");
  app.add_option("--scene", scene, "scene file (TOML); default: the config's, else the built-in phantom");
  app.add_option("--set", o.scene_overrides, "override a scene key: dotted.key=value (repeatable)");
  app.add_option("--display", display, "auto, kms, window or headless")
      ->check(CLI::IsMember({"auto", "kms", "window", "headless"}));
  app.add_option("--size", size, "window/headless size WIDTHxHEIGHT");
  app.add_option("--backend", backend, "cpu, cuda or auto")->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--present", o.present, "how frames reach the screen: auto (zero-copy with CUDA), zero-copy or upload")
      ->check(CLI::IsMember({"auto", "zero-copy", "upload"}));
  app.add_option("--script", o.script_path, "timed control events to play (format: app/kiosk/script.h)");
  app.add_option("--replay", o.replay_paths, "input-hub capture to replay through the bindings (repeatable)");
  app.add_option("--dump-state", o.dump_state_path, "write the control state and timings as JSON at exit and on SIGUSR1");
  app.add_option("--frames-out,--save-frames", o.frames_out_dir, "save every presented frame (rendered image, no HUD) here");
  app.add_option("--max-frames,--frames", o.max_frames, "stop after this many presented frames")->check(CLI::Range(1L, 1L << 40));
  app.add_option("--state-file", state_file, "last view and lens (overrides state.file)");
  app.add_option("--snapshot-dir", snapshot_dir, "where snapshots go (overrides output.snapshot_dir)");
  app.add_option("--screenshot", o.screenshot_path, "at exit, save the last shown framebuffer, HUD included (.png)");
  app.add_flag("--no-hud", no_hud, "start with the HUD hidden");
  app.add_flag("--keep-running", o.keep_running, "headless: keep running after the view has converged");
  app.add_option("--study", o.study_path, "reader study file (study mode)");
  app.add_option("--reader", o.study_reader, "study mode: pseudonymous reader ID (default: asked on screen)");
  app.add_flag("--author", o.study_author, "study mode: author cases (save the view, mark, edit, delete)");
  std::string store;
  app.add_option("--store", store, "study store folder (overrides store.folder): the study browser");
  app.add_option("--browser", o.browser, "with a store: start on the study list (list), on the scene (viewer), or off")
      ->check(CLI::IsMember({"list", "viewer", "off"}));
  CLI11_PARSE(app, argc, argv);

  int w = 0, h = 0;
  if (!size.empty()) {
    char tail = 0;
    if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 16384 || h > 16384)
      throw fdvr::InputError("--size " + size + ": expected WIDTHxHEIGHT, each 16..16384");
  }
  o.display_given = !display.empty();
  o.command_line = [=](fdvr::KioskConfig& c) {
    if (!scene.empty()) c.scene_path = scene;
    if (!display.empty()) c.display = display;
    if (!backend.empty()) c.backend = backend;
    if (!state_file.empty()) c.state_file = state_file;
    if (!snapshot_dir.empty()) c.snapshot_dir = snapshot_dir;
    if (!store.empty()) c.intake.store_folder = store;
    if (no_hud) c.hud_visible = false;
    if (w > 0) c.display_options.width = w, c.display_options.height = h;
  };
  if (!config.empty()) o.config = fdvr::load_kiosk_config(config);
  o.config_path = config;
  o.command_line(o.config);
  return fdvr::run_kiosk(o);
}

}  // namespace

int main(int argc, char** argv) { return fdvr::run_tool("focusdvr", [&] { return run(argc, argv); }); }
