#include "script.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "platform/error.h"

namespace fdvr {

namespace {

[[noreturn]] void fail(const std::string& origin, int line, const std::string& what) {
  throw InputError(origin + ":" + std::to_string(line) + ": " + what);
}

bool parse_number(const std::string& s, double* out) {
  try {
    size_t used = 0;
    double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

Script parse_script(const std::string& text, const std::string& origin,
                    const std::function<bool(const std::string&)>& known) {
  Script s;
  s.origin = origin;
  std::istringstream in(text);
  std::string raw;
  int n = 0;
  std::int64_t prev_ms = 0;
  while (std::getline(in, raw)) {
    ++n;
    if (auto hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
    std::istringstream ls(raw);
    std::vector<std::string> f;
    for (std::string w; ls >> w;) f.push_back(w);
    if (f.empty()) continue;
    if (f.size() < 3) fail(origin, n, "expected WHEN CONTROL CHANGE [VALUE], got \"" + raw + "\"");
    ScriptLine l;
    l.line = n;
    if (f[0] == "converged") {
      l.after_converged = true;
      l.time_ms = prev_ms;
    } else {
      const bool rel = f[0][0] == '+';
      double t;
      if (!parse_number(rel ? f[0].substr(1) : f[0], &t) || t < 0)
        fail(origin, n, "time \"" + f[0] + "\": expected milliseconds (1500), +milliseconds (+250) or converged");
      l.time_ms = rel ? prev_ms + std::int64_t(std::llround(t)) : std::int64_t(std::llround(t));
      if (l.time_ms < prev_ms) fail(origin, n, "time " + f[0] + " is earlier than the previous line's (" + std::to_string(prev_ms) + " ms)");
    }
    prev_ms = l.time_ms;
    l.event.control = f[1];
    if (known && !known(f[1])) fail(origin, n, "unknown control \"" + f[1] + "\" (see config/controls.md)");
    const std::string& ch = f[2];
    if (ch == "set") l.event.change = ControlChange::Absolute;
    else if (ch == "add") l.event.change = ControlChange::Relative;
    else if (ch == "trigger") l.event.change = ControlChange::Trigger;
    else if (ch == "hold") l.event.change = ControlChange::Hold;
    else fail(origin, n, "change \"" + ch + "\": expected set, add, trigger or hold");
    const bool wants_value = l.event.change != ControlChange::Trigger;
    if (wants_value && f.size() != 4) fail(origin, n, "\"" + ch + "\" needs one VALUE");
    if (!wants_value && f.size() != 3) fail(origin, n, "\"trigger\" takes no value");
    if (wants_value && !parse_number(f[3], &l.event.value)) fail(origin, n, "value \"" + f[3] + "\" is not a number");
    l.event.source = "script";
    s.lines.push_back(std::move(l));
  }
  return s;
}

Script load_script(const std::string& path, const std::function<bool(const std::string&)>& known) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the control script");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_script(ss.str(), path, known);
}

std::vector<ControlEvent> ScriptPlayer::poll(std::int64_t now_ns, bool converged) {
  std::vector<ControlEvent> out;
  while (next_ < script_.lines.size()) {
    const ScriptLine& l = script_.lines[next_];
    if (l.after_converged) {
      // Only once everything before it has been applied and rendered to convergence.
      if (!converged || !out.empty()) break;
      shift_ns_ = now_ns - (start_ns_ + l.time_ms * 1000000);  // later times count from here
    } else if (start_ns_ + shift_ns_ + l.time_ms * 1000000 > now_ns) {
      break;
    }
    ControlEvent e = l.event;
    // Stamped when the line was due, as a knob stamps its event when turned: a line that falls due while a
    // frame is being rendered waits for the next poll, and that wait is part of its control-to-present latency.
    // (A "converged" line is due now: its shift makes the two equal.)
    e.time_ns = start_ns_ + shift_ns_ + l.time_ms * 1000000;
    out.push_back(std::move(e));
    ++next_;
  }
  return out;
}

std::int64_t ScriptPlayer::ns_until_next(std::int64_t now_ns) const {
  if (finished()) return -1;
  const ScriptLine& l = script_.lines[next_];
  if (l.after_converged) return 0;
  return std::max<std::int64_t>(0, start_ns_ + shift_ns_ + l.time_ms * 1000000 - now_ns);
}

}  // namespace fdvr
