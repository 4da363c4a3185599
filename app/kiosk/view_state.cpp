#include "view_state.h"

#include <algorithm>
#include <cmath>

#include "app/scene/scene_build.h"
#include "kernels/focal_plane.h"

namespace fdvr {

namespace {

void volume_corners(const Volume& v, Vec3 out[8]) {
  for (int c = 0; c < 8; ++c)
    out[c] = v.index_to_patient.point({c & 1 ? float(v.dims.x) - 0.5f : -0.5f, c & 2 ? float(v.dims.y) - 0.5f : -0.5f,
                                       c & 4 ? float(v.dims.z) - 0.5f : -0.5f});
}

}  // namespace

DepthRange volume_depth_range(const Camera& cam, const Volume& v) {
  Vec3 corners[8];
  volume_corners(v, corners);
  DepthRange r{1e30f, -1e30f};
  for (const Vec3& c : corners) {
    float d = dot(c - cam.position, cam.forward);
    r.near_mm = std::min(r.near_mm, d);
    r.far_mm = std::max(r.far_mm, d);
  }
  return r;
}

KioskView::KioskView(Scene base, const Volume& volume, int width, int height) : base_(std::move(base)) {
  // preset.next cycles only through presets this volume can take: an HU preset on a volume without a known HU
  // mapping is refused by the TF builder, and a control must never stop the kiosk.
  for (const std::string& name : preset_names()) {
    Scene s = base_;
    apply_preset(s, name);
    if (s.tf.units != "HU" || volume.units == "HU") presets_.push_back(name);
  }
  Camera c = build_camera(base_.camera, volume, width, height, &distance_);
  target_ = c.position + c.forward * distance_;
  start_position_ = c.position;
  start_forward_ = c.forward;
  Vec3 corners[8];
  volume_corners(volume, corners);
  for (const Vec3& p : corners) radius_ = std::max(radius_, length(p - target_));
}

void KioskView::configure(ControlRegistry& c) const {
  const LensSpec& l = base_.lens;
  float focus = l.focus_mm ? *l.focus_mm : distance_;
  if (!l.focus_mm && has_focus_point_) focus = dot(focus_point_ - start_position_, start_forward_);
  // L must exceed the focal length; with a fixed magnification f = mL/(1+m) < L always holds.
  const double lo = l.focal_length_mm ? *l.focal_length_mm + 1.0 : 1.0;
  const double hi = std::max<double>(lo + 1.0, 8.0 * (distance_ + radius_));
  c.set_range("focus_distance", lo, hi, focus);
  c.set_range("aperture", 0, std::max(100.0, double(l.aperture_mm)), l.aperture_mm);
  c.set_range("focus_half_range", 0, std::max(2.0 * radius_, double(l.half_range_mm)), l.half_range_mm);
  c.set_range("focus.tilt_x", -kMaxTiltDeg, kMaxTiltDeg, l.tilt_x_deg);
  c.set_range("focus.tilt_y", -kMaxTiltDeg, kMaxTiltDeg, l.tilt_y_deg);
  c.set_range("camera.yaw", -180, 180, base_.camera.yaw_deg);
  c.set_range("camera.pitch", -89, 89, std::clamp(base_.camera.pitch_deg, -89.f, 89.f));
  c.set_range("camera.roll", -180, 180, base_.camera.roll_deg);
  c.set_range("camera.pan_x", -2.0 * radius_, 2.0 * radius_, 0);
  c.set_range("camera.pan_y", -2.0 * radius_, 2.0 * radius_, 0);
  c.set_range("fbcc.mode", 0, 3, int(base_.effects.fbcc));
  c.set_range("fbcc.strength", 0.05, 5, base_.effects.fbcc_strength);
  c.set_range("edge.color", 0, 2, int(base_.effects.edge));
  int preset = -1;
  for (size_t i = 0; i < presets_.size(); ++i)
    if (presets_[i] == base_.tf_preset && !base_.tf_preset.empty()) preset = int(i);
  c.set_range("preset.index", -1, double(presets_.size()) - 1, preset);
  std::vector<std::string> names;
  std::vector<int> blur;
  for (const Material& m : base_.tf.materials) {
    names.push_back(m.name);
    blur.push_back(m.blur);
  }
  c.set_materials(names, blur, l.n_max);
  c.reset_to_defaults();  // the scene's start values
}

TransferFunction KioskView::transfer_function(int preset_index) const {
  if (preset_index < 0 || preset_index >= int(presets_.size())) return base_.tf;
  // The scene's own preset is the scene's TF as written: the preset plus its window/level (tf.level_shift,
  // width_scale: e.g. the AVM CTA's -60 HU) and [tf.blur] overrides, which a fresh copy of the preset loses.
  if (presets_[size_t(preset_index)] == base_.tf_preset) return base_.tf;
  Scene s = base_;
  apply_preset(s, presets_[size_t(preset_index)]);
  return s.tf;
}

Scene KioskView::scene_for(const ControlRegistry& c, int width, int height) const {
  Scene s = base_;
  s.quality.width = width;
  s.quality.height = height;
  s.camera.yaw_deg = float(c.value("camera.yaw"));
  s.camera.pitch_deg = float(c.value("camera.pitch"));
  s.camera.roll_deg = float(c.value("camera.roll"));
  // Pan moves the orbit target in the image plane of the current orientation; zoom divides the distance.
  CameraSpec oriented = s.camera;
  oriented.target = target_;
  oriented.distance_mm = distance_;
  Volume unit;  // build_camera needs a volume only for defaults we have already fixed
  unit.dims = {1, 1, 1};
  Camera cam = build_camera(oriented, unit, width, height);
  s.camera.target = target_ + cam.right * float(c.value("camera.pan_x")) + cam.up * float(c.value("camera.pan_y"));
  s.camera.distance_mm = distance_ / std::exp2(float(c.value("camera.zoom")));

  s.lens.focus_mm = float(c.value("focus_distance"));
  s.lens.aperture_mm = float(c.value("aperture"));
  s.lens.half_range_mm = float(c.value("focus_half_range"));
  s.lens.tilt_x_deg = float(c.value("focus.tilt_x"));
  s.lens.tilt_y_deg = float(c.value("focus.tilt_y"));
  // The kiosk exists to look at depth of field: an aperture > 0 always blurs, even when the scene file had
  // DoF off (the dispatcher skips DoF work at aperture 0).
  if (s.effects.dof == "off") s.effects.dof = "stochastic";

  s.tf = transfer_function(int(c.value("preset.index")));
  bool any_blur = false;
  for (size_t i = 0; i < s.tf.materials.size(); ++i) {
    const std::string name = "material." + std::to_string(i) + ".blur";
    if (c.has(name)) s.tf.materials[i].blur = int(std::lround(c.value(name)));
    any_blur = any_blur || s.tf.materials[i].blur > 1;
  }
  s.effects.tfbb = s.effects.tfbb || any_blur;
  s.effects.fbcc = FbccMode(int(c.value("fbcc.mode")));
  s.effects.fbcc_strength = float(c.value("fbcc.strength"));
  s.effects.edge = EdgeColor(int(c.value("edge.color")));
  return s;
}

bool keep_focus_through_zoom(ControlRegistry& c, const KioskView& view, double zoom_before) {
  const double zoom = c.value("camera.zoom");
  if (zoom == zoom_before) return false;
  // scene_for: distance = start distance / 2^zoom.
  const double d0 = view.start_distance_mm() / std::exp2(zoom_before), d1 = view.start_distance_mm() / std::exp2(zoom);
  return c.set("focus_distance", c.value("focus_distance") + (d1 - d0));
}

}  // namespace fdvr
