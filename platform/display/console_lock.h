// The kiosk's hold on its Linux virtual terminal in KMS mode: no way out to a console from the keyboard.
//
// With KMS the kiosk owns the screen, but the kernel still feeds the keyboard to the VT it runs on: Ctrl+Alt+Fn
// would switch to a getty (a login prompt, then a shell), and keys would echo into the console under the
// picture. So, like a compositor's launcher, the kiosk sets its VT's keyboard mode to K_OFF (the kernel keyboard
// handler ignores every key: no VT switch, no echo; evdev readers, the input hub, still get the keys) and the
// VT to KD_GRAPHICS (the console never draws over the frame), and restores both on exit. systemd's TTYReset
// (config/systemd/focusdvr.service) restores them after a crash.
#pragma once

#include <functional>
#include <memory>
#include <string>

namespace fdvr {

// The few VT ioctls the lock uses, behind an interface so the lock's logic is tested without a console.
struct VtOps {
  virtual ~VtOps() = default;
  virtual bool get_keyboard_mode(int& mode) = 0;  // KDGKBMODE
  virtual bool set_keyboard_mode(int mode) = 0;   // KDSKBMODE
  virtual bool get_display_mode(int& mode) = 0;   // KDGETMODE
  virtual bool set_display_mode(int mode) = 0;    // KDSETMODE
  virtual std::string name() const = 0;
};

// The VT ioctls on this process's console: standard input when it is a VT (the systemd unit's TTYPath), else
// the controlling terminal when that is one. Null when the process has no VT (a desktop session, ssh, a test);
// `why` says so.
std::unique_ptr<VtOps> open_process_vt(std::string& why);

class ConsoleLock {
 public:
  // Takes the VT's keyboard and display; what could not be set is reported in `status()`, never thrown (a
  // kiosk without a VT still runs). ops may be null (nothing to lock).
  explicit ConsoleLock(std::unique_ptr<VtOps> ops);
  ~ConsoleLock();  // restores exactly what was changed
  ConsoleLock(const ConsoleLock&) = delete;
  ConsoleLock& operator=(const ConsoleLock&) = delete;

  bool keyboard_locked() const { return keyboard_changed_; }
  const std::string& status() const { return status_; }

 private:
  std::unique_ptr<VtOps> ops_;
  int saved_keyboard_ = 0, saved_display_ = 0;
  bool keyboard_changed_ = false, display_changed_ = false;
  std::string status_;
};

}  // namespace fdvr
