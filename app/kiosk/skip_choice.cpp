#include "skip_choice.h"

namespace fdvr {

bool SkipChoice::better(const Entry& e) {
  if (e.on.cost < 0.0 || e.off.cost < 0.0) return true;
  return e.on.cost <= e.off.cost;
}

SkipChoice::Entry& SkipChoice::entry(const std::string& key) {
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    if (entries_.size() >= max_keys_) {
      auto oldest = entries_.begin();
      for (auto i = entries_.begin(); i != entries_.end(); ++i)
        if (i->second.used < oldest->second.used) oldest = i;
      entries_.erase(oldest);
    }
    it = entries_.emplace(key, Entry{}).first;
  }
  it->second.used = ++clock_;
  return it->second;
}

bool SkipChoice::next(const std::string& key) {
  Entry& e = entry(key);
  // Each way first renders once untimed and then kTimedFramesEachWay timed frames, alternating.
  const int need = 1 + kTimedFramesEachWay;
  if (e.on.frames < need || e.off.frames < need) return e.on.frames <= e.off.frames;
  const bool best = better(e);
  if (e.since_probe >= probe_every_) return !best;
  return best;
}

void SkipChoice::report(const std::string& key, bool skipped, double ms, double work) {
  Entry& e = entry(key);
  Way& w = skipped ? e.on : e.off;
  const bool preferred_way = skipped == better(e);
  ++w.frames;
  if (preferred_way) ++e.since_probe;
  else e.since_probe = 0;  // the other way was just re-timed
  if (w.frames == 1 || !(ms >= 0.0) || !(work > 0.0)) return;  // the untimed first frame; nonsense times
  const double cost = ms / work;
  w.cost = w.cost < 0.0 ? cost : w.cost + smoothing_ * (cost - w.cost);
}

bool SkipChoice::preferred(const std::string& key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? true : better(it->second);
}

double SkipChoice::estimate(const std::string& key, bool skipped) const {
  auto it = entries_.find(key);
  if (it == entries_.end()) return -1.0;
  return skipped ? it->second.on.cost : it->second.off.cost;
}

}  // namespace fdvr
