// focusdvr-render: renders one image of a scene (or the built-in phantom) on the CPU or the GPU.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "kernels/focal_plane.h"
#include "kernels/pick.h"
#include "kernels/renderer.h"
#include "platform/error.h"
#include "platform/tool_main.h"
#include "platform/image/image_io.h"
#include "platform/io/volume_io.h"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"focusdvr-render: render one image of a CT scene with depth of field, TFBB and FBCC"};
  std::string scene_path, volume_path, preset, out, backend = "cpu", describe, json_out, series_uid;
  std::vector<std::string> export_args, overrides;
  bool json = false;
  int frames = 0;
  std::vector<float> along;
  app.add_option("scene", scene_path, "scene file (TOML); default: the built-in CT-angiography phantom");
  app.add_option("--volume", volume_path, "volume to render instead of the scene's (NIfTI file, DICOM file or folder)");
  app.add_option("--series-uid", series_uid, "DICOM: the SeriesInstanceUID to load when a folder holds several "
                                             "(same as --set volume.series_uid=UID)");
  app.add_option("--preset", preset, "transfer-function preset instead of the scene's (ct-angiography, bone, soft-tissue)");
  app.add_option("--out", out, "output image (.png or .pfm)");
  app.add_option("--set", overrides, "override a scene key: dotted.key=value (repeatable)");
  app.add_option("--backend", backend, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--frames", frames, "progressive frames to average (overrides quality.frames)")->check(CLI::Range(1, 65536));
  app.add_option("--focus-along", along, "X1 Y1 X2 Y2: tilt the plane of focus through the first opacity under "
                 "these two pixels (\"focus along\", kernels/DESIGN.md)")->expected(4);
  app.add_flag("--json", json, "print the settings used and the render time as JSON");
  app.add_option("--describe-volume", describe, "print the loaded volume (dims, spacing, geometry, values) as JSON");
  app.add_option("--export-volume", export_args, "PATH OUT.nii[.gz]: write exactly what the renderer samples")->expected(2);
  CLI11_PARSE(app, argc, argv);

  // Every path below reads the volume through the same scene (file + --set + --series-uid), so the series choice
  // and the value mapping are the same for rendering, --describe-volume and --export-volume.
  std::string text = scene_path.empty() ? std::string() : fdvr::read_scene_text(scene_path);
  if (!series_uid.empty()) overrides.push_back("volume.series_uid=\"" + series_uid + "\"");
  auto volume_scene = [&](const std::string& source) {
    fdvr::Scene s = fdvr::parse_scene_text(fdvr::apply_overrides(text, overrides),
                                           scene_path.empty() ? "<built-in>" : scene_path);
    s.volume.source = source;  // relative to the working directory, not the scene
    return s;
  };
  if (!describe.empty()) {
    std::cout << fdvr::describe_volume_json(fdvr::load_scene_volume(volume_scene(describe))) << "\n";
    return 0;
  }
  if (!export_args.empty()) {
    fdvr::export_nifti(fdvr::load_scene_volume(volume_scene(export_args[0])), export_args[1]);
    return 0;
  }
  if (out.empty()) throw fdvr::InputError("--out IMAGE.png is required");

  if (!volume_path.empty()) overrides.insert(overrides.begin(), "volume.source=\"" + volume_path + "\"");
  if (!preset.empty()) overrides.insert(overrides.begin(), "tf.preset=\"" + preset + "\"");
  fdvr::Scene scene = fdvr::parse_scene_text(fdvr::apply_overrides(text, overrides),
                                             scene_path.empty() ? "<built-in>" : scene_path);
  if (!volume_path.empty()) scene.volume.source = volume_path;  // relative to the working directory, not the scene
  if (frames > 0) scene.quality.frames = frames;

  fdvr::Volume volume = fdvr::load_scene_volume(scene);
  fdvr::RenderParams params = fdvr::build_render_params(scene, volume);
  fdvr::TransferTable table = fdvr::build_transfer_table(scene, volume);
  if (!along.empty()) {  // the kiosk's "focus along" with two given pixels: the fitted plane replaces the lens's
    fdvr::CpuSampler sampler{volume.voxels.data(), volume.dims.x, volume.dims.y, volume.dims.z};
    fdvr::Vec3 a, b;
    for (int i = 0; i < 2; ++i)
      if (!fdvr::first_hit_point(params, sampler, table.view(), along[2 * i], along[2 * i + 1], i ? &b : &a))
        throw fdvr::InputError("--focus-along: nothing opaque under pixel " + std::to_string(along[2 * i]) + ", " +
                               std::to_string(along[2 * i + 1]));
    const fdvr::FocalPlaneFit fit = fdvr::fit_focal_plane(params.camera, a, b);
    if (!(fit.focus_mm > 0.f)) throw fdvr::InputError("--focus-along: " + fit.problem);
    if (!fit.problem.empty()) spdlog::warn("--focus-along: {}", fit.problem);
    scene.lens.focus_mm = fit.focus_mm;
    scene.lens.tilt_x_deg = fit.tilt_x_deg;
    scene.lens.tilt_y_deg = fit.tilt_y_deg;
    params = fdvr::build_render_params(scene, volume);
    spdlog::info("focus along: focus_mm = {:.2f}, tilt_x_deg = {:.2f}, tilt_y_deg = {:.2f}", fit.focus_mm,
                 fit.tilt_x_deg, fit.tilt_y_deg);
  }
  auto renderer = fdvr::make_renderer(backend == "cuda" ? fdvr::Backend::Cuda : fdvr::Backend::Cpu);
  renderer->set_volume(volume);
  renderer->set_transfer(table);
  double total_ms = 0.0;
  fdvr::RenderStats stats;
  for (int k = 0; k < scene.quality.frames; ++k) {
    params.frame = uint32_t(k);
    total_ms += renderer->render(params, k > 0, k == 0 ? &stats : nullptr);
  }
  fdvr::Image image;
  renderer->read_image(image);
  fdvr::write_image(image, out);

  if (json) {
    nlohmann::json j;
    j["backend"] = backend;
    j["device"] = renderer->device_name();
    j["variant"] = fdvr::select_variant(params).name();
    j["volume"] = volume.source;
    j["dims"] = {volume.dims.x, volume.dims.y, volume.dims.z};
    j["image"] = {params.camera.width, params.camera.height};
    j["step_mm"] = params.step_mm;
    // The view exactly as the renderer casts it (patient mm, LPS), so peers can be given the same camera.
    const fdvr::Camera& c = params.camera;
    auto vec = [](fdvr::Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    j["camera"] = {{"position", vec(c.position)}, {"right", vec(c.right)}, {"up", vec(c.up)},
                   {"forward", vec(c.forward)}, {"pixel_pitch", c.pixel_pitch}};
    const fdvr::Affine& m = volume.index_to_patient;
    j["index_to_patient"] = {{m.A.m[0][0], m.A.m[0][1], m.A.m[0][2], m.t.x},
                             {m.A.m[1][0], m.A.m[1][1], m.A.m[1][2], m.t.y},
                             {m.A.m[2][0], m.A.m[2][1], m.A.m[2][2], m.t.z}};
    j["frames"] = scene.quality.frames;
    j["lens"] = {{"aperture_mm", params.lens.aperture_mm}, {"focus_mm", params.lens.focus_mm},
                 {"half_range_mm", params.lens.half_range_mm}, {"n_max", params.lens.n_max},
                 {"tilt_x_deg", scene.lens.tilt_x_deg}, {"tilt_y_deg", scene.lens.tilt_y_deg}};
    j["effects"] = {{"dof", scene.effects.dof}, {"tfbb", scene.effects.tfbb},
                    {"fbcc", fdvr::fbcc_name(scene.effects.fbcc)}, {"edge", fdvr::edge_name(scene.effects.edge)},
                    {"shading", scene.effects.shading}};
    j["render_ms_total"] = total_ms;
    j["render_ms_per_frame"] = total_ms / scene.quality.frames;
    if (stats.steps) {
      j["steps"] = stats.steps;
      j["volume_fetches"] = stats.volume_fetches;
      j["kernel_fetches"] = stats.kernel_fetches;
    }
    j["out"] = out;
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fdvr::run_tool("focusdvr-render", [&] { return run(argc, argv); }); }
