// The scene the kiosk opens with when none is configured: the built-in CT-angiography phantom shown the way
// the product is meant to be used, with depth of field on. The focus sits on the phantom's stenosis (the
// finding a reader would look at), the aperture is wide enough that the spine behind it and the far vessels
// are visibly blurred, the in-focus band has a real width (so the HUD's depth gauge draws it), and gradient
// shading is on. `--set` overrides apply over this text, so every value here can still be changed.
#pragma once

#include <string>

#include "kernels/common.h"

namespace fdvr {

// TOML scene text (app/scene/SCENE.md), parsed with the command line's --set overrides.
const std::string& first_run_scene_text();
// Where the first view focuses: the stenosis of the ct-angiography phantom (patient mm).
Vec3 first_run_focus_point();

}  // namespace fdvr
