// Folds one poll's control events so the kiosk applies at most one change per control and kind per
// frame, however many reports arrived: Relative changes of a control are summed, Absolute ones keep the
// latest, Hold keeps its transitions (a tap within one frame is not lost) minus repeats, and Trigger
// keeps at most kMaxTriggersPerControl presses (the rest are counted in `dropped_triggers`).
// The coalesced event carries the time of the earliest event folded into it (the worst-case latency).
#pragma once

#include <cstdint>
#include <vector>

#include "input/control_event.h"

namespace fdvr {

constexpr int kMaxTriggersPerControl = 4;

std::vector<ControlEvent> coalesce_control_events(std::vector<ControlEvent> events, std::uint64_t& dropped_triggers);

}  // namespace fdvr
