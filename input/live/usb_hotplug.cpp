// libusb 1.0.26 hotplug notifications, used only as a "something changed, rescan now" signal: the
// hidraw / evdev nodes are then found by enumeration (retried by the rescan timer, since ARRIVED fires
// before udev has created the node and applied permissions).
#include <libusb.h>

#include <atomic>
#include <thread>

#include "input/live/live_backends.h"

namespace fdvr {
namespace {

class LibusbHotplug : public UsbHotplug {
 public:
  LibusbHotplug(libusb_context* ctx, std::function<void()> on_change) : ctx_(ctx), on_change_(std::move(on_change)) {}
  bool start() {
    int rc = libusb_hotplug_register_callback(
        ctx_, libusb_hotplug_event(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        libusb_hotplug_flag(0), LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, &callback,
        this, &handle_);
    if (rc != LIBUSB_SUCCESS) return false;
    thread_ = std::thread([this] {
      while (!stop_) {
        timeval tv{0, 200'000};
        libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
      }
    });
    return true;
  }
  ~LibusbHotplug() override {
    stop_ = true;
    if (thread_.joinable()) {
      libusb_hotplug_deregister_callback(ctx_, handle_);  // also wakes the pump
      thread_.join();
    }
    libusb_exit(ctx_);
  }

 private:
  static int LIBUSB_CALL callback(libusb_context*, libusb_device*, libusb_hotplug_event, void* self) {
    static_cast<LibusbHotplug*>(self)->on_change_();
    return 0;  // stay registered
  }
  libusb_context* ctx_;
  std::function<void()> on_change_;
  libusb_hotplug_callback_handle handle_{};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

std::unique_ptr<UsbHotplug> start_usb_hotplug(std::function<void()> on_change, std::string& why_not) {
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) {
    why_not = "libusb_init failed";
    return nullptr;
  }
  if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
    why_not = "libusb has no hotplug support on this platform";
    libusb_exit(ctx);
    return nullptr;
  }
  auto hotplug = std::make_unique<LibusbHotplug>(ctx, std::move(on_change));
  if (!hotplug->start()) {
    why_not = "libusb hotplug registration failed (no udev/netlink in this container?)";
    return nullptr;
  }
  return hotplug;
}

}  // namespace fdvr
