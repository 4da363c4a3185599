// ConsoleLock (platform/display/console_lock.h) against a fake VT: it turns the console keyboard off and the VT
// to graphics while it lives, restores exactly the modes it found, and touches nothing it could not change.
#include <gtest/gtest.h>

#include <linux/kd.h>

#include <memory>
#include <vector>

#include "platform/display/console_lock.h"

namespace fdvr {
namespace {

struct FakeVt : VtOps {
  int keyboard = K_UNICODE, display = KD_TEXT;
  bool keyboard_refused = false;
  std::vector<std::string>* log;
  explicit FakeVt(std::vector<std::string>* l) : log(l) {}
  bool get_keyboard_mode(int& m) override { return m = keyboard, true; }
  bool set_keyboard_mode(int m) override {
    if (keyboard_refused) return false;
    log->push_back("kb " + std::to_string(m));
    return keyboard = m, true;
  }
  bool get_display_mode(int& m) override { return m = display, true; }
  bool set_display_mode(int m) override {
    log->push_back("mode " + std::to_string(m));
    return display = m, true;
  }
  std::string name() const override { return "/dev/tty1"; }
};

TEST(ConsoleLock, KeyboardOffAndGraphicsWhileHeldThenTheOldModesBack) {
  std::vector<std::string> log;
  auto vt = std::make_unique<FakeVt>(&log);
  FakeVt* raw = vt.get();
  raw->keyboard = K_XLATE;
  {
    ConsoleLock lock(std::move(vt));
    EXPECT_TRUE(lock.keyboard_locked());
    EXPECT_EQ(raw->keyboard, K_OFF);
    EXPECT_EQ(raw->display, KD_GRAPHICS);
    EXPECT_NE(lock.status().find("keyboard off"), std::string::npos) << lock.status();
    log.clear();
    // raw is owned by the lock; check the restore through the log.
  }
  EXPECT_EQ(log, (std::vector<std::string>{"mode " + std::to_string(KD_TEXT), "kb " + std::to_string(K_XLATE)}));
}

TEST(ConsoleLock, ARefusedKeyboardIsReportedAndNotRestored) {
  std::vector<std::string> log;
  auto vt = std::make_unique<FakeVt>(&log);
  vt->keyboard_refused = true;
  {
    ConsoleLock lock(std::move(vt));
    EXPECT_FALSE(lock.keyboard_locked());
    EXPECT_NE(lock.status().find("Ctrl+Alt+Fn"), std::string::npos) << lock.status();
    log.clear();
  }
  EXPECT_EQ(log, (std::vector<std::string>{"mode " + std::to_string(KD_TEXT)}));  // only what it changed
}

TEST(ConsoleLock, NoVtMeansNothingToDo) {
  ConsoleLock lock(nullptr);
  EXPECT_FALSE(lock.keyboard_locked());
  EXPECT_TRUE(lock.status().empty());
}

}  // namespace
}  // namespace fdvr
