// The author mode's "save the current view": a Scene written back as the project's scene TOML (SCENE.md),
// complete (every key, the TF's materials spelled out), so the case renders the same whatever the presets
// or defaults become later; and the thesis's method code of what the scene's effects show.
#pragma once

#include <string>

#include "app/scene/scene.h"

namespace fdvr {

// Scene TOML that parse_scene_text reads back to the same scene. A volume file path is written relative to
// `relative_to_dir` when that is given (study files keep their scans beside them), else as it is.
// `with_image_size` false leaves quality.width/height out: a study case is shown at the reader's screen
// (the study's image region), not at the size of the author's window.
std::string scene_to_toml(const Scene& scene, const std::string& relative_to_dir = "", bool with_image_size = true);

// "<FF|TFBB|DoF|TFBB+DoF>/<NCC|RFBO+|RFBO|YFCO>": TFBB when the effect is on and some material is blurred,
// DoF when the lens has an aperture and DoF is not off, the chroma from the FBCC mode.
std::string method_code_of(const Scene& scene);

}  // namespace fdvr
