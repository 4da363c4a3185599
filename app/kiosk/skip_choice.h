// quality.empty_space_skipping = "auto" (app/scene/scene.h): which way renders the kiosk's frames faster, measured.
// Skipping never changes a deterministic image (and leaves a stochastic one's statistics alone), only its time,
// and the balance depends on the scene and the image size: on an H100, ct-angio-avm with DoF took 1.98 ms with
// skipping and 1.64 ms without at 512^2, but 4.70 and 5.38 ms at 1080p (results/gpu-h100-2026-12-15). So each
// kind of frame (the caller's key: view variant, transfer function, size class) renders a few times each way, then
// keeps the faster, and every `probe_every` frames of that key renders the other way once more, so a view that turns
// the balance is followed. The kiosk asks it for moving frames and for deterministic variants (frame_renderer.cpp
// says why not for a stochastic still view). A way's cost is a running estimate of its time per unit of work (the caller's `work`:
// pixels per step factor, the adaptive-quality cost model), so frames of one key at slightly different sizes compare.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace fdvr {

class SkipChoice {
 public:
  // probe_every: frames of one key between re-timings of the way not taken; smoothing: weight of a new time in a
  // way's running estimate; max_keys: keys remembered (the least recently used is forgotten first).
  explicit SkipChoice(int probe_every = 120, double smoothing = 0.25, size_t max_keys = 64)
      : probe_every_(probe_every), smoothing_(smoothing), max_keys_(max_keys) {}

  // Whether the next frame of `key` should skip empty space.
  bool next(const std::string& key);
  // How long a frame of `key` took that skipped (or not), and how much work it was (> 0).
  void report(const std::string& key, bool skipped, double ms, double work);

  // The way currently preferred for `key` (true before anything is known: skipping is the safe default on large
  // images), and its estimates in ms per unit of work (negative while unmeasured).
  bool preferred(const std::string& key) const;
  double estimate(const std::string& key, bool skipped) const;

 private:
  struct Way {
    int frames = 0;          // frames reported (the first is not timed: a TF change builds the bricks in it)
    double cost = -1.0;      // smoothed ms per unit of work
  };
  struct Entry {
    Way on, off;
    int since_probe = 0;     // frames since the way not preferred was last rendered
    uint64_t used = 0;       // for forgetting the least recently used key
  };
  static constexpr int kTimedFramesEachWay = 2;  // timed frames of each way before the first choice
  static bool better(const Entry& e);            // true: skipping is preferred
  Entry& entry(const std::string& key);

  int probe_every_;
  double smoothing_;
  size_t max_keys_;
  uint64_t clock_ = 0;
  std::map<std::string, Entry> entries_;
};

}  // namespace fdvr
