#include "kms_select.h"

#include <cmath>
#include <cstdio>
#include <regex>

#include "platform/error.h"

namespace fdvr {

KmsModeRequest parse_kms_mode(const std::string& text) {
  KmsModeRequest r;
  if (text.empty() || text == "preferred") return r;
  static const std::regex re(R"(^\s*(\d{2,5})x(\d{2,5})(@(\d+(\.\d+)?))?\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, re))
    throw InputError("display.kms_mode = \"" + text + "\": expected \"preferred\", \"WIDTHxHEIGHT\" or \"WIDTHxHEIGHT@HZ\"");
  r.preferred = false;
  r.width = std::stoi(m[1]);
  r.height = std::stoi(m[2]);
  if (m[4].matched) r.refresh_hz = std::stod(m[4]);
  return r;
}

std::string describe_mode(const KmsMode& m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%dx%d@%.2f%s", m.width, m.height, m.refresh_hz, m.preferred ? " (preferred)" : "");
  return buf;
}

int select_connector(const std::vector<KmsConnector>& connectors, const std::string& wanted) {
  std::string present;
  for (size_t i = 0; i < connectors.size(); ++i) {
    const KmsConnector& c = connectors[i];
    present += (present.empty() ? "" : ", ") + c.name + (c.connected ? " (connected)" : " (disconnected)");
    if (!wanted.empty() && c.name == wanted) {
      if (!c.connected) throw InputError("display.kms_connector = \"" + wanted + "\": the connector has no display attached");
      if (c.modes.empty()) throw InputError("display.kms_connector = \"" + wanted + "\": the connector reports no modes");
      return int(i);
    }
  }
  if (!wanted.empty())
    throw InputError("display.kms_connector = \"" + wanted + "\": no such connector (present: " +
                     (present.empty() ? "none" : present) + ")");
  for (size_t i = 0; i < connectors.size(); ++i)
    if (connectors[i].connected && !connectors[i].modes.empty()) return int(i);
  throw InputError("no connected display connector (present: " + (present.empty() ? "none" : present) + ")");
}

int select_mode(const std::vector<KmsMode>& modes, const KmsModeRequest& req) {
  if (modes.empty()) throw InputError("the connector reports no modes");
  int best = -1;
  auto better = [&](const KmsMode& a, const KmsMode& b) {  // is a better than b (no preference known)?
    long aa = long(a.width) * a.height, ab = long(b.width) * b.height;
    return aa != ab ? aa > ab : a.refresh_hz > b.refresh_hz;
  };
  if (req.preferred) {
    for (size_t i = 0; i < modes.size(); ++i)
      if (modes[i].preferred && (best < 0 || better(modes[i], modes[size_t(best)]))) best = int(i);
    if (best >= 0) return best;
    for (size_t i = 0; i < modes.size(); ++i)
      if (best < 0 || better(modes[i], modes[size_t(best)])) best = int(i);
    return best;
  }
  for (size_t i = 0; i < modes.size(); ++i) {
    const KmsMode& m = modes[i];
    if (m.width != req.width || m.height != req.height) continue;
    if (req.refresh_hz > 0 && std::fabs(m.refresh_hz - req.refresh_hz) > 0.5) continue;
    if (best < 0 || m.refresh_hz > modes[size_t(best)].refresh_hz) best = int(i);
  }
  if (best >= 0) return best;
  std::string list;
  for (const KmsMode& m : modes) list += (list.empty() ? "" : ", ") + describe_mode(m);
  char want[64];
  if (req.refresh_hz > 0) std::snprintf(want, sizeof want, "%dx%d@%g", req.width, req.height, req.refresh_hz);
  else std::snprintf(want, sizeof want, "%dx%d", req.width, req.height);
  throw InputError(std::string("display.kms_mode = \"") + want + "\": the connector has no such mode (modes: " + list + ")");
}

}  // namespace fdvr
