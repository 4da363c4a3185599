// Rocking: motion parallax at full quality. The view swings a few degrees about the focus point, so what is
// in focus stays put while nearer and farther structures slide apart, the depth cue a still image lacks.
// A moving camera would be rendered at the adaptive (moving) quality; instead the kiosk renders K poses along
// the swing once, each to convergence, keeps them as RGBA8 frames, and plays them back at the display's rate.
// Any control change drops the frames (the view they show is no longer the view); any user input other than
// the rocking controls stops the rocking.
//
// Memory: K * width * height * 4 bytes in host memory (RGBA8, the presenter texture's format), e.g. K = 16 at
// 1920 x 1080: 132.7 MB. The GPU keeps only its usual frame and texture; playback uploads one frame per pose
// change (8.3 MB at 1080p).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "app/scene/rock_pose.h"
#include "kernels/image.h"

namespace fdvr {

class ControlRegistry;

// The K converged frames, RGBA8, top row first.
class RockCache {
 public:
  void reset(int poses, int width, int height);  // drops every frame
  void drop() { reset(int(frames_.size()), width_, height_); }
  bool matches(int poses, int width, int height) const {
    return int(frames_.size()) == poses && width_ == width && height_ == height;
  }
  int next_missing() const;  // the first pose without a frame, -1 when all are there
  bool complete() const { return next_missing() < 0 && !frames_.empty(); }
  int ready() const;
  void store(int pose, const Image& converged);  // rounded like the presenter's upload
  const std::vector<std::uint8_t>& frame(int pose) const { return frames_[size_t(pose)]; }
  std::size_t bytes() const;  // memory held now
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::vector<std::vector<std::uint8_t>> frames_;
  int width_ = 0, height_ = 0;
};

// What the rock needs from the kiosk, as plain calls, so the player does not depend on how the loop is built.
struct RockHost {
  std::function<Scene(int width, int height)> scene;  // the view as the controls have it now, full size
  // Renders progressive frame `frame` of `scene` (its TF current on the renderer), accumulating when asked.
  std::function<void(const Scene& scene, std::uint32_t frame, bool accumulate)> render;
  std::function<void(Image& out)> read_image;         // the renderer's accumulated image
  std::function<void(const std::uint8_t* rgba, int width, int height)> show;  // upload, draw, HUD, present
  std::function<void(int ready, int poses)> progress;  // a pose converged (the HUD may show it); optional
  std::function<void(double seconds)> wait;             // block for input up to this long
};

// The rocking state machine: start/stop, the cache, filling it pose by pose, and playback by the swing's phase.
class RockPlayer {
 public:
  void start(std::int64_t now_ns);
  void stop();                       // frees the frames
  bool active() const { return active_; }
  void drop() { cache_.drop(), refined_ = 0, shown_ = -1; }  // any control changed: the poses are stale
  // One step: one refinement frame of the next missing pose (not shown), or the pose due now (shown, or a
  // short wait when the screen already shows it). Returns true when a frame was presented.
  bool step(const RockHost& host, const RockSettings& s, float focus_mm, int refine_frames, int width, int height,
            std::int64_t now_ns);
  const RockCache& cache() const { return cache_; }
  long presented() const { return presented_; }
  int shown() const { return shown_; }  // the pose on screen, -1 none

 private:
  RockCache cache_;
  bool active_ = false;
  int refined_ = 0, shown_ = -1;
  long presented_ = 0;
  std::int64_t start_ns_ = 0;   // the swing's phase 0
  bool playback_starting_ = false;  // the cache just filled: the next step's time is phase 0
};

// Reads the [rocking] defaults into the rocking controls (camera.rock_amplitude, _period, _axis).
void configure_rock_controls(ControlRegistry& controls, const RockSettings& defaults);
// The settings the controls have now (poses and idle time from `defaults`).
RockSettings rock_settings(const ControlRegistry& controls, const RockSettings& defaults);
// Whether a user event addressed to `control` stops a running rock (everything but the rocking controls).
bool stops_rocking(const std::string& control);

}  // namespace fdvr
