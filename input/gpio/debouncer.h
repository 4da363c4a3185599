// User-space debounce for push buttons and foot switches on GPIO lines (the libgpiod 1.6 / v1 uAPI has no
// kernel debounce). Eager scheme: a change of the stable level is accepted at once (no added latency for
// the press), then the line is ignored for `holdoff_ns`; when the hold-off ends the latest raw level is
// compared with the stable one and, if they differ, that change is accepted too (and starts a new
// hold-off). So bounce during the hold-off is swallowed, but a release inside it is never lost.
// Time comes from the edge events' timestamps; advance(now) closes a hold-off with no further edges.
#pragma once

#include <cstdint>
#include <vector>

namespace fdvr {

struct DebouncedChange {
  int level;
  std::int64_t time_ns;
};

class Debouncer {
 public:
  explicit Debouncer(std::int64_t holdoff_ns = 10'000'000, int initial_level = 0)
      : holdoff_ns_(holdoff_ns), stable_(initial_level != 0), raw_(stable_) {}

  // A raw edge; appends accepted changes (0, 1 or 2 of them) to `out`.
  void edge(int level, std::int64_t time_ns, std::vector<DebouncedChange>& out);
  // No edge until `now_ns`: ends a hold-off that has expired.
  void advance(std::int64_t now_ns, std::vector<DebouncedChange>& out);

  int level() const { return stable_; }
  std::int64_t holdoff_ns() const { return holdoff_ns_; }
  std::uint64_t suppressed_edges() const { return suppressed_; }

 private:
  std::int64_t holdoff_ns_;
  int stable_, raw_;
  bool locked_ = false;
  std::int64_t locked_until_ = 0;
  std::uint64_t suppressed_ = 0;
};

}  // namespace fdvr
