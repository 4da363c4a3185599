// focusdvr-bench-intake: how long a series from the study store takes from "open" to its first rendered frame:
// through the parse kept from its arrival (what the kiosk does) and, for comparison, through the DICOM loader on
// its files (scan, decode, resample). A benchmark, run by scripts/bench/dicom-intake.sh; prints JSON.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <iostream>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "kernels/renderer.h"
#include "platform/store/study_store.h"
#include "platform/tool_main.h"

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct FirstFrame {
  double upload_s = 0, render_s = 0;  // the volume and its tables into the renderer; the first frame's render
};

// Builds the default scene's parameters for `v`, hands the volume to the renderer and renders one full-focus
// frame: the first frame a reader sees. The upload is what the "open" ends with; the render follows it.
FirstFrame first_frame(const fdvr::Volume& v, int size) {
  fdvr::Scene scene = fdvr::default_scene();
  scene.quality.width = scene.quality.height = size;
  const double t0 = now_s();
  fdvr::RenderParams params = fdvr::build_render_params(scene, v);
  fdvr::TransferTable table = fdvr::build_transfer_table(scene, v);
  auto renderer = fdvr::make_renderer(fdvr::Backend::Cpu);
  renderer->set_volume(v);
  renderer->set_transfer(table);
  const double t1 = now_s();
  renderer->render(params, false, nullptr);
  return {t1 - t0, now_s() - t1};
}

int run(int argc, char** argv) {
  CLI::App app{"focusdvr-bench-intake: open-to-first-frame time of a series in the study store"};
  std::string root, uid;
  int size = 512;
  app.add_option("--store", root, "study store folder")->required();
  app.add_option("--series", uid, "SeriesInstanceUID")->required();
  app.add_option("--size", size, "first frame size (pixels, square)");
  CLI11_PARSE(app, argc, argv);
  fdvr::store::StoreConfig c;
  c.root = root;
  c.keep_free_bytes = 0;
  auto store = fdvr::store::StudyStore::open(c);
  auto info = store->series_by_uid(uid);
  if (!info) throw fdvr::InputError(root + ": no series " + uid);
  nlohmann::json out = {{"series", uid}, {"instances", info->instance_count},
                        {"state", fdvr::store::state_name(info->state)}, {"frame_size", size}};
  for (const bool cached : {true, false}) {
    double t0 = now_s();
    fdvr::Volume v;
    if (cached) {
      v = store->load_series(uid, {});
    } else {
      fdvr::LoadOptions o;
      o.series_uid = uid;
      v = fdvr::load_volume(info->folder, o);
    }
    const double load = now_s() - t0;
    const FirstFrame f = first_frame(v, size);
    out[cached ? "from_store_parse" : "from_files"] = {
        {"load_s", load}, {"upload_s", f.upload_s}, {"open_s", load + f.upload_s}, {"first_render_s", f.render_s},
        {"first_frame_s", f.upload_s + f.render_s}, {"open_to_first_frame_s", load + f.upload_s + f.render_s},
        {"dims", {v.dims.x, v.dims.y, v.dims.z}}};
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fdvr::run_tool("focusdvr-bench-intake", [&] { return run(argc, argv); }); }
