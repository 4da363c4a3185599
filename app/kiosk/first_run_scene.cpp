#include "first_run_scene.h"

#include "app/scene/phantoms.h"

namespace fdvr {

const std::string& first_run_scene_text() {
  // Chosen by looking at the result (README "First run"): an oblique view from the front-left and a little above,
  // closer than the fitted distance, so depth runs across the image. At this aperture the stenosis and the
  // renal branch around it are sharp while the far posterior-lateral vessel, the far ends of the branches
  // and the spine behind the aorta are clearly blurred. The lumen (blur 1 in the angiography preset) takes the
  // depth-of-field blur of its depth; wall and bone keep their TFBB blur (design section 5).
  static const std::string text = R"(# built-in first-run scene
[volume]
source = "phantom:ct-angiography"

[tf]
preset = "ct-angiography"

[camera]
yaw = 25.0
pitch = 15.0
distance = 700.0

[lens]
aperture_mm = 60.0
half_range_mm = 10.0

[effects]
dof = "stochastic"
shading = true
)";
  return text;
}

Vec3 first_run_focus_point() {
  for (const Landmark& l : phantom_landmarks("ct-angiography"))
    if (l.name == "stenosis") return l.position;
  return {0, 0, 0};
}

}  // namespace fdvr
