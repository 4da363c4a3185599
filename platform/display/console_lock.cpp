#include "platform/display/console_lock.h"

#include <fcntl.h>
#include <linux/kd.h>
#include <linux/vt.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fdvr {
namespace {

class LinuxVt final : public VtOps {
 public:
  LinuxVt(int fd, bool owned, std::string name) : fd_(fd), owned_(owned), name_(std::move(name)) {}
  ~LinuxVt() override {
    if (owned_) ::close(fd_);
  }
  bool get_keyboard_mode(int& mode) override { return ::ioctl(fd_, KDGKBMODE, &mode) == 0; }
  bool set_keyboard_mode(int mode) override { return ::ioctl(fd_, KDSKBMODE, mode) == 0; }
  bool get_display_mode(int& mode) override { return ::ioctl(fd_, KDGETMODE, &mode) == 0; }
  bool set_display_mode(int mode) override { return ::ioctl(fd_, KDSETMODE, mode) == 0; }
  std::string name() const override { return name_; }

 private:
  int fd_;
  bool owned_;
  std::string name_;
};

// A VT answers VT_GETSTATE; a pseudo-terminal or a serial line does not.
bool is_vt(int fd) {
  vt_stat st{};
  return ::ioctl(fd, VT_GETSTATE, &st) == 0;
}

}  // namespace

std::unique_ptr<VtOps> open_process_vt(std::string& why) {
  if (::isatty(STDIN_FILENO) && is_vt(STDIN_FILENO)) {
    const char* n = ::ttyname(STDIN_FILENO);
    return std::make_unique<LinuxVt>(STDIN_FILENO, false, n ? n : "standard input");
  }
  const int fd = ::open("/dev/tty", O_RDWR | O_CLOEXEC | O_NOCTTY);
  if (fd >= 0) {
    if (is_vt(fd)) return std::make_unique<LinuxVt>(fd, true, "/dev/tty");
    ::close(fd);
  }
  why = "the kiosk has no virtual terminal (start it through config/systemd/focusdvr.service, which gives it tty1)";
  return nullptr;
}

ConsoleLock::ConsoleLock(std::unique_ptr<VtOps> ops) : ops_(std::move(ops)) {
  if (!ops_) return;
  const std::string vt = ops_->name();
  if (ops_->get_keyboard_mode(saved_keyboard_) && ops_->set_keyboard_mode(K_OFF)) {
    keyboard_changed_ = true;
  } else {
    status_ = vt + ": cannot turn the console keyboard off (" + std::strerror(errno) +
              "): Ctrl+Alt+Fn can switch away from the kiosk";
  }
  if (ops_->get_display_mode(saved_display_) && ops_->set_display_mode(KD_GRAPHICS)) {
    display_changed_ = true;
  } else if (status_.empty()) {
    status_ = vt + ": cannot set the console to graphics mode (" + std::string(std::strerror(errno)) + ")";
  }
  if (status_.empty()) status_ = vt + ": console keyboard off and graphics mode on while the kiosk runs";
}

ConsoleLock::~ConsoleLock() {
  if (!ops_) return;
  if (display_changed_) ops_->set_display_mode(saved_display_);
  if (keyboard_changed_) ops_->set_keyboard_mode(saved_keyboard_);
}

}  // namespace fdvr
