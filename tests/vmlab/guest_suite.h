// The fixture every vmlab suite shares: one boot of the guest for the whole suite (SetUpTestSuite), a skip with
// the lab's reason where it cannot run, and the readers the checks use on the run's folder (text files, the
// kiosk's state dumps, a control's value, a device's entry). A suite derives from GuestSuite<Itself> and names
// its guest script in a static `guest()`.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "vm_lab.h"

namespace fdvr::vmlab {

struct GuestSpec {
  std::string group, script;
  double timeout_s = 480;
  std::vector<std::string> env;
  std::string screen = "640x400";
};

template <class Suite>
class GuestSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    skip_ = unavailable_reason();
    if (!skip_.empty()) return;
    const GuestSpec g = Suite::guest();
    run_ = new RunResult(run_guest(g.group, g.script, g.timeout_s, g.env, g.screen));
    if (run_->exit_code != 0) failure_ = describe_failed_run(*run_, g.timeout_s);
  }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << "vmlab unavailable: " << skip_;
    // The whole story once, with the suite's first case; the others point to it.
    if (run_->exit_code != 0)
      FAIL() << std::exchange(failure_, "the guest's run failed (exit " + std::to_string(run_->exit_code) +
                                            "): see the suite's first case");
  }

  static const RunResult& run() { return *run_; }
  static std::string out(const std::string& name) { return run_->out_dir + "/" + name; }
  static std::string text(const std::string& name) { return read_text(out(name)); }
  // A state dump the guest script saved (an empty object when it is missing or not JSON).
  static nlohmann::json dump(const std::string& name) {
    const std::string s = text(name);
    return s.empty() ? nlohmann::json::object() : nlohmann::json::parse(s, nullptr, false);
  }
  static double control(const nlohmann::json& d, const std::string& name) {
    return d.contains("controls") ? d["controls"].value(name, -1e9) : -1e9;
  }
  // The dump's entry for the device `name` (its "devices" array), or an empty object.
  static nlohmann::json device(const nlohmann::json& d, const std::string& name) {
    if (d.contains("devices"))
      for (const nlohmann::json& e : d["devices"])
        if (e["name"] == name) return e;
    return nlohmann::json::object();
  }

 private:
  static inline std::string skip_, failure_;
  static inline RunResult* run_ = nullptr;
};

}  // namespace fdvr::vmlab
