// focusdvr-uhid-play: a hid-recorder capture played through the kernel. It creates a virtual HID device with
// /dev/uhid (the capture's descriptor, name, bus, vendor and product), so the kernel binds hid-generic and makes
// the same hidraw and evdev nodes a plugged-in device would; then it sends the capture's reports with their
// timing. `# focusdvr: unplug` / `# focusdvr: replug` lines in the capture (or --unplug-at) destroy the device
// mid-stream and create it again, as pulling and re-plugging the cable does.
//   focusdvr-uhid-play capture.hid                       play once, as recorded
//   focusdvr-uhid-play capture.hid --wait-signal 30      after each (re)creation, play on at SIGUSR1 (a test
//                                                        sends it once the program under test has the device open:
//                                                        the kernel's own keyboard handler opens new devices at
//                                                        once, so "somebody opened it" proves nothing)
//   focusdvr-uhid-play capture.hid --unplug-at 20 --replug-after-ms 1500
// Output reports the host writes (a 3D mouse's LED) are printed to stdout, one `output: ID BYTES` line each;
// progress goes to stderr. Needs write access to /dev/uhid (root, or a udev rule).
#include <fcntl.h>
#include <linux/uhid.h>
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <csignal>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include "input/replay/recordings.h"
#include "platform/error.h"

namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_go = 0;

struct Options {
  std::string capture;
  size_t device = 0;
  double wait_signal_s = 0;
  long unplug_at = -1;
  double replug_after_ms = 1000;
  double speed = 1.0;
  double linger_ms = 500;
  double unplug_settle_ms = 300;
};

class UhidDevice {
 public:
  explicit UhidDevice(const fdvr::HidRecording& rec) : rec_(rec) {
    fd_ = open("/dev/uhid", O_RDWR | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error(std::string("/dev/uhid: ") + std::strerror(errno) + " (is uhid loaded? root?)");
  }
  ~UhidDevice() {
    if (created_) destroy();
    close(fd_);
  }
  void create() {
    uhid_event ev{};
    ev.type = UHID_CREATE2;
    std::snprintf(reinterpret_cast<char*>(ev.u.create2.name), sizeof ev.u.create2.name, "%s", rec_.identity.name.c_str());
    std::snprintf(reinterpret_cast<char*>(ev.u.create2.phys), sizeof ev.u.create2.phys, "focusdvr-uhid-play");
    if (rec_.descriptor.size() > sizeof ev.u.create2.rd_data) throw std::runtime_error("report descriptor too long for uhid");
    ev.u.create2.rd_size = std::uint16_t(rec_.descriptor.size());
    std::memcpy(ev.u.create2.rd_data, rec_.descriptor.data(), rec_.descriptor.size());
    ev.u.create2.bus = rec_.identity.bus;
    ev.u.create2.vendor = rec_.identity.vid;
    ev.u.create2.product = rec_.identity.pid;
    send(ev, "UHID_CREATE2");
    created_ = true;
    opened_ = false;
    ++creations_;
    reports_at_create_ = reports_;
    std::fprintf(stderr, "uhid: created %04x:%04x:%04x \"%s\" (%zu-byte descriptor)\n", rec_.identity.bus, rec_.identity.vid,
                 rec_.identity.pid, rec_.identity.name.c_str(), rec_.descriptor.size());
  }
  void destroy() {
    std::fprintf(stderr, "uhid: %ld reports sent to this instance\n", reports_ - reports_at_create_);
    uhid_event ev{};
    ev.type = UHID_DESTROY;
    send(ev, "UHID_DESTROY");
    created_ = false;
    opened_ = false;
    std::fprintf(stderr, "uhid: destroyed\n");
  }
  void input(const std::vector<std::uint8_t>& bytes) {
    uhid_event ev{};
    ev.type = UHID_INPUT2;
    ev.u.input2.size = std::uint16_t(std::min(bytes.size(), sizeof ev.u.input2.data));
    std::memcpy(ev.u.input2.data, bytes.data(), ev.u.input2.size);
    send(ev, "UHID_INPUT2");
    ++reports_;
  }
  // Answers the kernel (open/close, output reports, feature requests) for up to `ms`.
  void service(double ms) {
    const auto end = Clock::now() + std::chrono::duration<double, std::milli>(ms);
    do {
      const double left = std::chrono::duration<double, std::milli>(end - Clock::now()).count();
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, std::max(0, int(left))) <= 0) continue;
      uhid_event ev{};
      if (read(fd_, &ev, sizeof ev) <= 0) continue;
      handle(ev);
    } while (Clock::now() < end);
  }
  // Waits (answering the kernel meanwhile) until SIGUSR1 arrives; false after `s` seconds.
  bool wait_signal(double s) {
    const auto end = Clock::now() + std::chrono::duration<double>(s);
    while (!g_go && Clock::now() < end) service(20);
    const bool got = g_go;
    g_go = 0;
    return got;
  }
  bool opened() const { return opened_; }
  long reports() const { return reports_; }
  int creations() const { return creations_; }

 private:
  void send(const uhid_event& ev, const char* what) {
    if (write(fd_, &ev, sizeof ev) != ssize_t(sizeof ev))
      throw std::runtime_error(std::string("uhid: ") + what + " failed: " + std::strerror(errno));
  }
  void handle(const uhid_event& ev) {
    switch (ev.type) {
      case UHID_OPEN:
        opened_ = true;
        std::fprintf(stderr, "uhid: opened by a reader\n");
        break;
      case UHID_CLOSE:
        opened_ = false;
        std::fprintf(stderr, "uhid: closed by its last reader\n");
        break;
      case UHID_OUTPUT: {
        std::printf("output:");
        for (unsigned i = 0; i < ev.u.output.size; ++i) std::printf(" %02x", ev.u.output.data[i]);
        std::printf("\n");
        std::fflush(stdout);
        break;
      }
      case UHID_GET_REPORT: {  // no feature reports in a capture: say so at once (the caller would wait 5 s)
        uhid_event r{};
        r.type = UHID_GET_REPORT_REPLY;
        r.u.get_report_reply.id = ev.u.get_report.id;
        r.u.get_report_reply.err = EIO;
        send(r, "UHID_GET_REPORT_REPLY");
        break;
      }
      case UHID_SET_REPORT: {
        uhid_event r{};
        r.type = UHID_SET_REPORT_REPLY;
        r.u.set_report_reply.id = ev.u.set_report.id;
        r.u.set_report_reply.err = 0;
        send(r, "UHID_SET_REPORT_REPLY");
        std::printf("feature:");
        for (unsigned i = 0; i < ev.u.set_report.size; ++i) std::printf(" %02x", ev.u.set_report.data[i]);
        std::printf("\n");
        std::fflush(stdout);
        break;
      }
      default: break;
    }
  }
  const fdvr::HidRecording& rec_;
  int fd_ = -1;
  bool created_ = false, opened_ = false;
  long reports_ = 0, reports_at_create_ = 0;
  int creations_ = 0;
};

int play(const Options& o) {
  const std::vector<fdvr::HidRecording> recs = fdvr::parse_hid_recording(fdvr::read_text_file(o.capture), o.capture);
  if (o.device >= recs.size()) throw fdvr::InputError(o.capture + ": has " + std::to_string(recs.size()) + " device(s)");
  const fdvr::HidRecording& rec = recs[o.device];
  if (rec.descriptor.empty()) throw fdvr::InputError(o.capture + ": no R: (report descriptor) line");
  UhidDevice dev(rec);
  dev.create();
  auto wait_reader = [&] {
    if (o.wait_signal_s > 0 && !dev.wait_signal(o.wait_signal_s)) {
      std::fprintf(stderr, "uhid: no go-ahead (SIGUSR1) within %.0f s\n", o.wait_signal_s);
      return false;
    }
    return true;
  };
  if (!wait_reader()) return 3;
  // The capture's clock, shifted by every pause the playback made (waiting for a reader after a replug).
  const std::int64_t first = rec.records.empty() ? 0 : rec.records.front().time_ns;
  auto start = Clock::now();
  long data = 0;
  // hidapi (0.13) reports a removed device as soon as poll() says so, before the reports still queued on the
  // node: a report sent in the last moment before a pull is lost, as it may be with a real cable. The player
  // gives the reader time to take what was sent, so a test can count every report.
  auto settle_then_destroy = [&] {
    const auto paused = Clock::now();
    dev.service(o.unplug_settle_ms);
    dev.destroy();
    start += Clock::now() - paused;
  };
  auto replug = [&](double after_ms) {
    settle_then_destroy();
    const auto paused = Clock::now();
    dev.service(after_ms);
    dev.create();
    if (!wait_reader()) return false;
    start += Clock::now() - paused;
    return true;
  };
  bool unplugged = false;
  for (const fdvr::HidRecord& r : rec.records) {
    const auto due = start + std::chrono::nanoseconds(std::int64_t(double(r.time_ns - first) / o.speed));
    const double wait_ms = std::chrono::duration<double, std::milli>(due - Clock::now()).count();
    if (wait_ms > 0) dev.service(wait_ms);
    if (r.kind == fdvr::RecordKind::Unplug) {
      settle_then_destroy();
      unplugged = true;
      continue;
    }
    if (r.kind == fdvr::RecordKind::Replug) {
      const auto paused = Clock::now();
      dev.service(o.replug_after_ms);
      dev.create();
      unplugged = false;
      if (!wait_reader()) return 3;
      start += Clock::now() - paused;
      continue;
    }
    if (unplugged) continue;
    if (data == o.unplug_at && !replug(o.replug_after_ms)) return 3;
    dev.input(r.bytes);
    ++data;
  }
  if (rec.truncated) dev.destroy();  // a capture cut off mid-line ends with the device gone
  dev.service(o.linger_ms);          // let the last reports be read before the device goes
  std::fprintf(stderr, "uhid: played %ld reports, device created %d time(s)\n", dev.reports(), dev.creations());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Plays a hid-recorder capture through the kernel as a virtual HID device (/dev/uhid)"};
  app.add_option("capture", o.capture, "hid-recorder capture (R:, N:, I:, E: lines)")->required();
  app.add_option("--device", o.device, "which device of a multi-device capture (D: n), from 0");
  app.add_option("--wait-signal", o.wait_signal_s,
                 "after creating the device (first and after each replug) wait up to this many seconds for SIGUSR1");
  app.add_option("--unplug-at", o.unplug_at, "destroy the device before this data report (from 0) and create it again");
  app.add_option("--replug-after-ms", o.replug_after_ms, "how long the device stays unplugged")->check(CLI::Range(0.0, 600000.0));
  app.add_option("--unplug-settle-ms", o.unplug_settle_ms, "pause between the last report and an unplug")
      ->check(CLI::Range(0.0, 60000.0));
  app.add_option("--speed", o.speed, "playback speed factor")->check(CLI::Range(0.01, 100.0));
  app.add_option("--linger-ms", o.linger_ms, "keep the device this long after the last report")->check(CLI::Range(0.0, 600000.0));
  CLI11_PARSE(app, argc, argv);
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_go = 1; };
  sigaction(SIGUSR1, &sa, nullptr);  // no SA_RESTART: the poll in service() wakes up
  try {
    return play(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "focusdvr-uhid-play: %s\n", e.what());
    return 1;
  }
}
