#include "platform_report.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace fdvr {

JetsonPower parse_nvpmodel_query(const std::string& text) {
  JetsonPower p;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::string key = "NV Power Mode:";
    if (auto k = line.find(key); k != std::string::npos) {
      p.is_jetson = true;
      p.mode_name = line.substr(k + key.size());
      p.mode_name.erase(0, p.mode_name.find_first_not_of(" \t"));
      while (!p.mode_name.empty() && (p.mode_name.back() == ' ' || p.mode_name.back() == '\r')) p.mode_name.pop_back();
    } else if (p.is_jetson && p.mode_id < 0 && !line.empty() && line.find_first_not_of("0123456789 \r") == std::string::npos) {
      p.mode_id = std::stoi(line);
    }
  }
  p.max_mode = p.is_jetson && (p.mode_id == 0 || p.mode_name.find("MAXN") != std::string::npos);
  return p;
}

std::vector<std::string> jetson_report(std::vector<std::string>* warnings) {
  std::vector<std::string> out;
  std::ifstream model("/proc/device-tree/model");
  std::string name;
  if (!model || !std::getline(model, name) || name.find("Jetson") == std::string::npos) return out;
  while (!name.empty() && name.back() == '\0') name.pop_back();
  out.push_back("board: " + name);
  std::string text;
  if (FILE* p = popen("nvpmodel -q 2>/dev/null", "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) text += buf;
    pclose(p);
  }
  JetsonPower pw = parse_nvpmodel_query(text);
  if (!pw.is_jetson) {
    if (warnings) warnings->push_back("nvpmodel -q gave no power mode (is nvpmodel installed?)");
  } else {
    out.push_back("power mode: " + pw.mode_name + " (id " + std::to_string(pw.mode_id) + ")");
    if (!pw.max_mode && warnings)
      warnings->push_back("the Jetson is not in its maximum power mode (" + pw.mode_name +
                          "): run `sudo nvpmodel -m 0 && sudo jetson_clocks` for full speed");
  }
  std::ifstream gpu_cur("/sys/devices/gpu.0/devfreq/17000000.gv11b/cur_freq"),
      gpu_max("/sys/devices/gpu.0/devfreq/17000000.gv11b/max_freq");
  long cur = 0, max = 0;
  if (gpu_cur >> cur && gpu_max >> max) {
    out.push_back("GPU clock: " + std::to_string(cur / 1000000) + " / " + std::to_string(max / 1000000) + " MHz");
    if (cur < max && warnings) warnings->push_back("GPU clock below its maximum: jetson_clocks is not active");
  }
  return out;
}

}  // namespace fdvr
