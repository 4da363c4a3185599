// The control vocabulary of config/controls.md, so a bindings file with a typo ("focus_distnce") fails at
// load with a message instead of silently doing nothing. A test checks this list against controls.md.
#pragma once

#include <string>
#include <vector>

namespace fdvr {

const std::vector<std::string>& known_control_names();
bool is_known_control(const std::string& name);

}  // namespace fdvr
