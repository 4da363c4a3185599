// From the control values to the Scene the renderer sees: the kiosk's one step between "controls" and
// "render". The scene file gives the start view; the controls move from there.
#pragma once

#include "app/scene/scene.h"
#include "controls.h"
#include "kernels/volume.h"

namespace fdvr {

struct DepthRange {
  float near_mm = 0, far_mm = 0;  // camera depth of the volume box's closest and farthest corner
};

class KioskView {
 public:
  // The start distance fits the volume into a width x height view (the display's aspect).
  KioskView(Scene base, const Volume& volume, int width, int height);

  // Ranges and defaults that depend on the scene and volume; call after loading and after preset changes.
  void configure(ControlRegistry& controls) const;
  // Makes the start focus the depth of a patient point in the start view (the first-run scene focuses on
  // its finding); a scene's own lens.focus_mm still wins.
  void set_focus_point(Vec3 patient_mm) { focus_point_ = patient_mm, has_focus_point_ = true; }
  // The scene as the controls have it now, for a w x h image.
  Scene scene_for(const ControlRegistry& controls, int width, int height) const;
  // The TF of preset `index` (-1: the scene's own).
  TransferFunction transfer_function(int preset_index) const;

  const Scene& base() const { return base_; }
  float start_distance_mm() const { return distance_; }
  float radius_mm() const { return radius_; }

 private:
  Scene base_;
  Vec3 target_;
  float distance_ = 0, radius_ = 0;
  Vec3 start_position_, start_forward_;
  Vec3 focus_point_;
  bool has_focus_point_ = false;
  std::vector<std::string> presets_;
};

DepthRange volume_depth_range(const Camera& camera, const Volume& volume);

// Zoom moves the camera along its view axis; the focus distance is measured from the camera. Without a
// correction, zooming in leaves the focus at its old distance, behind the structure that was sharp (often
// outside the volume: an open aperture then blurs everything). Moves focus_distance by the camera's change
// of distance since `zoom_before`, so the same point of the volume stays in focus. Returns whether it moved.
bool keep_focus_through_zoom(ControlRegistry& controls, const KioskView& view, double zoom_before);

}  // namespace fdvr
