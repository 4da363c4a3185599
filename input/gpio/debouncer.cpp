#include "input/gpio/debouncer.h"

namespace fdvr {

void Debouncer::advance(std::int64_t now_ns, std::vector<DebouncedChange>& out) {
  while (locked_ && now_ns >= locked_until_) {
    locked_ = false;
    if (raw_ != stable_) {
      // The level settled differently from what was accepted: accept it, at the hold-off's end.
      stable_ = raw_;
      out.push_back({stable_, locked_until_});
      locked_ = true;
      locked_until_ += holdoff_ns_;
    }
  }
}

void Debouncer::edge(int level, std::int64_t time_ns, std::vector<DebouncedChange>& out) {
  advance(time_ns, out);
  raw_ = level != 0;
  if (locked_) {
    ++suppressed_;
    return;
  }
  if (raw_ == stable_) return;  // e.g. two events of the same type (the v1 uAPI reports the level read)
  stable_ = raw_;
  out.push_back({stable_, time_ns});
  locked_ = true;
  locked_until_ = time_ns + holdoff_ns_;
}

}  // namespace fdvr
