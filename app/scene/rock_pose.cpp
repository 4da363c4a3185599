#include "rock_pose.h"

#include <algorithm>
#include <cmath>

namespace fdvr {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The orbit camera's offset from its target (scene_build.cpp's build_camera): unit, towards the camera.
Vec3 orbit_offset(double yaw_deg, double pitch_deg) {
  const double y = yaw_deg * kPi / 180.0, p = pitch_deg * kPi / 180.0;
  return {float(-std::sin(y) * std::cos(p)), float(-std::cos(y) * std::cos(p)), float(std::sin(p))};
}

}  // namespace

double rock_angle_deg(const RockSettings& s, int pose) {
  if (s.poses < 2) return 0.0;
  const int k = std::clamp(pose, 0, s.poses - 1);
  const double phase = -0.5 * kPi + kPi * double(k) / double(s.poses - 1);
  return k == (s.poses - 1) / 2.0 ? 0.0 : s.amplitude_deg * std::sin(phase);  // the middle pose exactly 0
}

int rock_pose_at(const RockSettings& s, double elapsed_s) {
  if (s.poses < 2) return 0;
  // The swing's position sin(2 pi t / T) in [-1, 1], as a phase in [-pi/2, pi/2]: the pose nearest in phase.
  const double p = std::sin(2.0 * kPi * std::max(0.0, elapsed_s) / std::max(1e-3, s.period_s));
  const double u = (std::asin(std::clamp(p, -1.0, 1.0)) + 0.5 * kPi) / kPi;
  return std::clamp(int(std::lround(u * double(s.poses - 1))), 0, s.poses - 1);
}

void rock_camera(CameraSpec& c, float focus_mm, double angle_deg, int axis) {
  if (!c.target || !c.distance_mm || angle_deg == 0.0) return;  // pose 0 is the still view itself, bit for bit
  const float d = *c.distance_mm;
  // The focus point F lies on the view axis at the focus distance: F = T + offset * (D - L). Turning the orbit
  // and moving the target so that F = T' + offset' * (D - L) turns the camera about F.
  const Vec3 f = *c.target + orbit_offset(c.yaw_deg, c.pitch_deg) * (d - focus_mm);
  if (axis == 0) c.yaw_deg += float(angle_deg);
  else c.pitch_deg = std::clamp(c.pitch_deg + float(angle_deg), -89.9f, 89.9f);
  c.target = f - orbit_offset(c.yaw_deg, c.pitch_deg) * (d - focus_mm);
}

}  // namespace fdvr
