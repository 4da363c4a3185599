// The last view and lens, kept across restarts (a crash, a power cut, a watchdog restart): the persisted
// control values in a small TOML file, written atomically (temporary file, fsync, rename) so a kill at any
// moment leaves either the old or the new file, never half of one; writes are debounced so a knob turning
// for a minute costs a few writes, not thousands.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace fdvr {

struct SavedState {
  std::string scene;  // the scene it belongs to (a state for another scene is not restored)
  std::map<std::string, double> controls;
};

void write_state_atomic(const std::string& path, const SavedState& state);
// nullopt when the file does not exist; InputError naming the file for a corrupt one.
std::optional<SavedState> read_state(const std::string& path);

class StateSaver {
 public:
  StateSaver(std::string path, std::int64_t debounce_ns) : path_(std::move(path)), debounce_ns_(debounce_ns) {}
  bool enabled() const { return !path_.empty(); }
  void changed(std::int64_t now_ns) {
    if (!dirty_) first_change_ns_ = now_ns;
    dirty_ = true;
    last_change_ns_ = now_ns;
  }
  // Writes when the state has been quiet for the debounce time (or has kept changing for 4x that long).
  bool maybe_save(std::int64_t now_ns, const SavedState& state);
  void flush(const SavedState& state);  // at exit
  std::uint64_t writes() const { return writes_; }

 private:
  std::string path_;
  std::int64_t debounce_ns_;
  bool dirty_ = false;
  std::int64_t first_change_ns_ = 0, last_change_ns_ = 0;
  std::uint64_t writes_ = 0;
};

}  // namespace fdvr
