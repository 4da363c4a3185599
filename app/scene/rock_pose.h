// The poses of a rocking view (motion parallax): the orbit camera turned a few degrees about the focus point,
// along one sinusoidal cycle. Used by the kiosk's rocking mode (app/kiosk/rocking.h) and the bench's
// --rocking mode, so both render the same poses.
#pragma once

#include "scene.h"

namespace fdvr {

struct RockSettings {
  double amplitude_deg = 3.0;  // half the swing
  double period_s = 2.0;       // one full cycle
  int axis = 0;                // 0: about the patient's head axis (side to side), 1: about the image's horizontal axis
  int poses = 16;              // K: frames along one cycle
  double after_idle_s = 0.0;   // start by itself after this much time without input; 0 = only on the control
};

// The swing is the angle amplitude * sin(2 pi t / period). Its K poses are K distinct angles from -amplitude to
// +amplitude, pose k at amplitude * sin(-pi/2 + pi k / (K - 1)): equally spaced in the swing's phase, so
// playback shows each for the same time (the two end poses half as long) and passes each twice per cycle,
// going and coming back. With K odd the middle pose is the still view (angle exactly 0).
double rock_angle_deg(const RockSettings& s, int pose);
// The pose to show `elapsed_s` after the rocking started: the one nearest in phase; elapsed 0 is the middle.
int rock_pose_at(const RockSettings& s, double elapsed_s);
// Turns an orbit camera (target, distance, yaw, pitch set) by `angle_deg` about the focus point, the point at
// the lens's focus distance on the view axis: the camera keeps its distance to that point and looks at it.
// Angle 0 leaves the camera exactly as it is.
void rock_camera(CameraSpec& camera, float focus_mm, double angle_deg, int axis);

}  // namespace fdvr
