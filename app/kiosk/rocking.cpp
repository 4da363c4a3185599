#include "rocking.h"

#include <algorithm>
#include <cmath>

#include "controls.h"
#include "platform/image/image_io.h"

namespace fdvr {

void RockCache::reset(int poses, int width, int height) {
  frames_.assign(size_t(std::max(0, poses)), {});
  width_ = width;
  height_ = height;
}

int RockCache::next_missing() const {
  for (size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].empty()) return int(i);
  return -1;
}

int RockCache::ready() const {
  int n = 0;
  for (const auto& f : frames_) n += !f.empty();
  return n;
}

void RockCache::store(int pose, const Image& img) {
  if (pose < 0 || pose >= int(frames_.size()) || img.width != width_ || img.height != height_) return;
  std::vector<std::uint8_t>& out = frames_[size_t(pose)];
  out.resize(img.pixels.size() * 4);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const Vec4& p = img.pixels[i];
    out[i * 4] = to_u8(p.x);
    out[i * 4 + 1] = to_u8(p.y);
    out[i * 4 + 2] = to_u8(p.z);
    out[i * 4 + 3] = 255;
  }
}

std::size_t RockCache::bytes() const {
  std::size_t n = 0;
  for (const auto& f : frames_) n += f.size();
  return n;
}

void RockPlayer::start(std::int64_t now_ns) {
  active_ = true;
  cache_.reset(0, 0, 0);  // sized by the first step
  refined_ = 0;
  shown_ = -1;
  presented_ = 0;
  start_ns_ = now_ns;
}

void RockPlayer::stop() {
  active_ = false;
  cache_.reset(0, 0, 0);
  refined_ = 0;
  shown_ = -1;
}

bool RockPlayer::step(const RockHost& host, const RockSettings& s, float focus_mm, int refine, int w, int h,
                      std::int64_t now_ns) {
  if (!active_) return false;
  if (!cache_.matches(s.poses, w, h)) cache_.reset(s.poses, w, h), refined_ = 0, shown_ = -1;
  if (const int pose = cache_.next_missing(); pose >= 0) {
    // Full quality: every pose at full resolution and step, converged like a still view.
    Scene scene = host.scene(w, h);
    rock_camera(scene.camera, focus_mm, rock_angle_deg(s, pose), s.axis);
    host.render(scene, std::uint32_t(refined_), refined_ > 0);
    if (++refined_ >= std::max(1, refine)) {
      Image img;
      host.read_image(img);
      cache_.store(pose, img);
      refined_ = 0;
      // Playback starts in the middle of the swing at its first present, however long this last render took.
      if (cache_.complete()) playback_starting_ = true;
      if (host.progress) host.progress(cache_.ready(), s.poses);
    }
    return false;
  }
  if (playback_starting_) start_ns_ = now_ns, playback_starting_ = false;
  const int pose = rock_pose_at(s, double(now_ns - start_ns_) * 1e-9);
  if (pose == shown_) {  // the screen already shows it: look again in a quarter of a pose's time
    if (host.wait) host.wait(0.25 * s.period_s / (2.0 * s.poses));
    return false;
  }
  host.show(cache_.frame(pose).data(), w, h);
  shown_ = pose;
  ++presented_;
  return true;
}

void configure_rock_controls(ControlRegistry& c, const RockSettings& d) {
  c.set_range("camera.rock_amplitude", 0.5, 15, d.amplitude_deg);
  c.set_range("camera.rock_period", 0.5, 20, d.period_s);
  c.set_range("camera.rock_axis", 0, 1, d.axis);
  for (const char* n : {"camera.rock_amplitude", "camera.rock_period", "camera.rock_axis"})
    c.set(n, c.find(n)->default_value);  // the configured values, not the registry's built-in ones
}

RockSettings rock_settings(const ControlRegistry& c, const RockSettings& d) {
  RockSettings s = d;
  s.amplitude_deg = c.value("camera.rock_amplitude");
  s.period_s = c.value("camera.rock_period");
  s.axis = int(c.value("camera.rock_axis"));
  return s;
}

bool stops_rocking(const std::string& control) { return control.rfind("camera.rock", 0) != 0; }

}  // namespace fdvr
