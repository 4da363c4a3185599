// The host side of the virtual hardware lab (scripts/vmlab/): boots the guest once for a group of tests, serves
// the guest script's requests to QEMU's monitor (screendump, sendkey) while it runs, and hands back the run's
// folder for the tests to check. The guest runs the host's own root read-only, so the binaries under test are the
// ones just built.
#pragma once

#include <string>
#include <vector>

namespace fdvr::vmlab {

// Why the lab cannot run here (no QEMU, no kernel package: scripts/vmlab/setup.sh said so), or empty.
std::string unavailable_reason();

struct RunResult {
  int exit_code = -1;         // QEMU's exit code; -1000 when the guest ran past the time limit (then killed)
  double wall_s = 0;          // boot to power-off, host wall time
  std::string out_dir;        // the run's folder (the guest wrote its results here)
  std::string console;        // the guest's serial console (kernel messages, guest script output)
  std::vector<std::string> requests;  // monitor requests served, in order, for failure messages
};

// Boots the guest with `guest_script` (a file under tests/vmlab/guest/) and serves its requests until it powers
// off or `timeout_s` passes. The run's folder is emptied first; `env` lines ("NAME=value") are written to
// env.sh there for the guest script (BUILD, SRC and OUT are always set).
// `screen` is virtio-gpu's size (the KMS mode the kiosk gets): the input groups use a small one, since every
// frame the emulated CPU renders costs seconds.
RunResult run_guest(const std::string& group, const std::string& guest_script, double timeout_s,
                    const std::vector<std::string>& env = {}, const std::string& screen = "640x400");

// What a failed run leaves to go on: whether it ran out of time, the console, the files the guest script wrote
// (in the order it wrote them, so the last one says how far it got) and the end of the kiosk's log.
std::string describe_failed_run(const RunResult& r, double timeout_s);

// Helpers for the checks.
std::string read_text(const std::string& path);
bool exists(const std::string& path);
// "key=value key=value" -> value of key, or "" (vmlab-vt-state's output).
std::string field(const std::string& line, const std::string& key);

}  // namespace fdvr::vmlab
