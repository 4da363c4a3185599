#pragma once
// The most recent timing samples of a long-running kiosk, for its mean/p50/p99 report.
//
// A kiosk runs for days, so the samples live in a ring of fixed capacity that is allocated and touched once, at
// construction: the resident memory is then flat from the first frame (the hour-long soak found growing vectors
// here adding ~4% an hour). The report covers the last `capacity` samples; total() still counts every one.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace fdvr {

class SampleWindow {
 public:
  explicit SampleWindow(std::size_t capacity = 16384) : ring_(capacity > 0 ? capacity : 1, 0.0) {}

  void add(double v) {
    ring_[next_] = v;
    next_ = (next_ + 1) % ring_.size();
    ++total_;
  }
  // Every sample ever added, including those the window has dropped.
  std::size_t total() const { return total_; }
  // The samples in the window (at most capacity), oldest first.
  std::vector<double> values() const {
    const std::size_t n = std::min(total_, ring_.size());
    std::vector<double> out;
    out.reserve(n);
    const std::size_t start = total_ > ring_.size() ? next_ : 0;
    for (std::size_t i = 0; i < n; ++i) out.push_back(ring_[(start + i) % ring_.size()]);
    return out;
  }
  std::size_t capacity() const { return ring_.size(); }

 private:
  std::vector<double> ring_;
  std::size_t next_ = 0, total_ = 0;
};

}  // namespace fdvr
