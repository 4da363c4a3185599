// What the kiosk logs about the machine at start: the GPU and driver, and on a Jetson the power mode and
// clock state, with a warning when the board is not in its maximum mode (the most common "why is it slow").
#pragma once

#include <string>
#include <vector>

namespace fdvr {

struct JetsonPower {
  bool is_jetson = false;
  std::string mode_name;  // "MAXN", "15W", ...
  int mode_id = -1;
  bool max_mode = false;  // mode 0 / MAXN is every Jetson's maximum
};

// Parses `nvpmodel -q` output: "NV Power Mode: MAXN\n0\n".
JetsonPower parse_nvpmodel_query(const std::string& text);

// Lines to log: the Jetson model and power mode (read from the device tree and nvpmodel) and warnings.
std::vector<std::string> jetson_report(std::vector<std::string>* warnings);

}  // namespace fdvr
