#include "input/hub/coalesce.h"

#include <algorithm>
#include <map>
#include <string>

namespace fdvr {

std::vector<ControlEvent> coalesce_control_events(std::vector<ControlEvent> events, std::uint64_t& dropped_triggers) {
  std::vector<ControlEvent> out;
  std::map<std::pair<std::string, int>, std::size_t> slot;  // (control, change) -> index in out
  std::map<std::string, int> triggers;
  std::map<std::string, double> last_hold;
  for (ControlEvent& e : events) {
    switch (e.change) {
      case ControlChange::Relative:
      case ControlChange::Absolute: {
        auto key = std::make_pair(e.control, int(e.change));
        auto it = slot.find(key);
        if (it == slot.end()) {
          slot[key] = out.size();
          out.push_back(std::move(e));
          break;
        }
        ControlEvent& into = out[it->second];
        if (e.change == ControlChange::Relative) into.value += e.value;
        else into.value = e.value;
        into.time_ns = std::min(into.time_ns, e.time_ns);
        if (into.source != e.source && into.source.find(e.source) == std::string::npos) into.source += "+" + e.source;
        break;
      }
      case ControlChange::Trigger:
        if (++triggers[e.control] > kMaxTriggersPerControl) ++dropped_triggers;
        else out.push_back(std::move(e));
        break;
      case ControlChange::Hold: {
        auto it = last_hold.find(e.control);
        if (it != last_hold.end() && it->second == e.value) break;
        last_hold[e.control] = e.value;
        out.push_back(std::move(e));
        break;
      }
    }
  }
  return out;
}

}  // namespace fdvr
