// From a validated Scene and its loaded Volume to what the renderer consumes: RenderParams and the baked TF.
#pragma once

#include "kernels/render_params.h"
#include "kernels/transfer_function.h"
#include "kernels/volume.h"
#include "scene.h"

namespace fdvr {

// Loads the scene's volume: a built-in phantom or a file/folder through platform/io.
// read_patient_identity: see LoadOptions (the kiosk's privacy.show_patient); tools never ask for it.
Volume load_scene_volume(const Scene& scene, bool read_patient_identity = false);

// Throws InputError for lens settings without a real image (L <= f) and for a TF written in HU on a volume whose
// values are not HU.
RenderParams build_render_params(const Scene& scene, const Volume& volume);
TransferTable build_transfer_table(const Scene& scene, const Volume& volume);

// The camera alone (also used by the kiosk when the view moves).
Camera build_camera(const CameraSpec& spec, const Volume& volume, int width, int height, float* distance_out = nullptr);
// The focal length the lens settings imply (from focal_length_mm, or f = m L / (1 + m) from the magnification).
float focal_length_mm(const LensSpec& lens, float focus_mm);

}  // namespace fdvr
