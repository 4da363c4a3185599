// Guest-side virtual evdev devices for the lab, made by the kernel's uinput: a Griffin PowerMate (REL_DIAL, BTN_0,
// the MSC_PULSELED LED) and a keyboard-style foot switch (PCsensor 0c45:7404, keys a b c). Each run plays a fixed
// sequence in segments: the device is created, the tool waits for SIGUSR1 (sent once the kiosk has it open),
// plays the segment, and is destroyed; then the next segment re-creates it (an unplug and replug).
//   vmlab-uinput powermate SEGMENTS     dial steps +1 every 150 ms (8, then 4 in each later segment), a button
//                                       tap at the end of the last
//   vmlab-uinput pedal SEGMENTS         one tap of "a" per segment
// Besides, the tool reads the device's own event node through a second, ordinary evdev reader: when another
// program holds EVIOCGRAB, that reader gets nothing. It prints, on stdout, one line per segment:
//   segment=1 sent_keys=2 sent_rel=8 seen_by_other_reader=0 led=8388736,...
// (led: every MSC_PULSELED value written to the device, as uinput hands them back).
#include <fcntl.h>
#include <linux/input.h>
#include <linux/uinput.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <string>
#include <thread>
#include <vector>

namespace {

volatile std::sig_atomic_t g_go = 0;
using Clock = std::chrono::steady_clock;

struct Device {
  int fd = -1;        // /dev/uinput
  int reader = -1;    // an ordinary (non-grabbing) reader of the device's event node
  std::string node;
  std::vector<int> led;
  int seen_by_reader = 0;

  void emit(int type, int code, int value) {
    input_event ev{};
    ev.type = std::uint16_t(type);
    ev.code = std::uint16_t(code);
    ev.value = value;
    if (write(fd, &ev, sizeof ev) != ssize_t(sizeof ev)) std::perror("uinput write");
  }
  void syn() { emit(EV_SYN, SYN_REPORT, 0); }
  // Reads back LED writes (uinput) and what the second reader got, for `ms`.
  void service(int ms) {
    const auto end = Clock::now() + std::chrono::milliseconds(ms);
    do {
      pollfd p[2] = {{fd, POLLIN, 0}, {reader, POLLIN, 0}};
      const int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count());
      if (poll(p, reader >= 0 ? 2 : 1, std::max(0, left)) <= 0) continue;
      input_event ev;
      if (p[0].revents & POLLIN)
        while (read(fd, &ev, sizeof ev) == ssize_t(sizeof ev))
          if (ev.type == EV_MSC && ev.code == MSC_PULSELED) led.push_back(ev.value);
      if (reader >= 0 && (p[1].revents & POLLIN))
        while (read(reader, &ev, sizeof ev) == ssize_t(sizeof ev))
          if (ev.type == EV_KEY || ev.type == EV_REL) ++seen_by_reader;
    } while (Clock::now() < end);
  }
};

bool create(Device& d, bool powermate) {
  d.fd = open("/dev/uinput", O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (d.fd < 0) {
    std::perror("/dev/uinput");
    return false;
  }
  uinput_setup us{};
  us.id.bustype = BUS_USB;
  if (powermate) {
    ioctl(d.fd, UI_SET_EVBIT, EV_KEY);
    ioctl(d.fd, UI_SET_KEYBIT, BTN_0);
    ioctl(d.fd, UI_SET_EVBIT, EV_REL);
    ioctl(d.fd, UI_SET_RELBIT, REL_DIAL);
    ioctl(d.fd, UI_SET_EVBIT, EV_MSC);
    ioctl(d.fd, UI_SET_MSCBIT, MSC_PULSELED);
    us.id.vendor = 0x077d;
    us.id.product = 0x0410;
    us.id.version = 0x0311;
    std::snprintf(us.name, sizeof us.name, "Griffin PowerMate");
  } else {
    ioctl(d.fd, UI_SET_EVBIT, EV_KEY);
    for (int k : {KEY_A, KEY_B, KEY_C}) ioctl(d.fd, UI_SET_KEYBIT, k);
    us.id.vendor = 0x0c45;
    us.id.product = 0x7404;
    std::snprintf(us.name, sizeof us.name, "PCsensor FootSwitch");
  }
  if (ioctl(d.fd, UI_DEV_SETUP, &us) != 0 || ioctl(d.fd, UI_DEV_CREATE) != 0) {
    std::perror("UI_DEV_CREATE");
    return false;
  }
  char sys[64] = {};
  ioctl(d.fd, UI_GET_SYSNAME(sizeof sys), sys);
  const std::string dir = std::string("/sys/class/input/") + sys;
  for (int i = 0; i < 100 && d.node.empty(); ++i) {  // the event node comes a moment after the input device
    if (DIR* dd = opendir(dir.c_str())) {
      while (dirent* e = readdir(dd))
        if (std::strncmp(e->d_name, "event", 5) == 0) d.node = std::string("/dev/input/") + e->d_name;
      closedir(dd);
    }
    if (d.node.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (int i = 0; i < 100 && d.reader < 0 && !d.node.empty(); ++i) {
    d.reader = open(d.node.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (d.reader < 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::fprintf(stderr, "uinput: created %s at %s\n", us.name, d.node.c_str());
  return true;
}

void destroy(Device& d) {
  if (d.reader >= 0) close(d.reader);
  ioctl(d.fd, UI_DEV_DESTROY);
  close(d.fd);
  d = Device{};
  std::fprintf(stderr, "uinput: destroyed\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::strcmp(argv[1], "powermate") != 0 && std::strcmp(argv[1], "pedal") != 0)) {
    std::fprintf(stderr, "usage: %s powermate|pedal SEGMENTS\n", argv[0]);
    return 2;
  }
  const bool powermate = std::strcmp(argv[1], "powermate") == 0;
  const int segments = std::atoi(argv[2]);
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_go = 1; };
  sigaction(SIGUSR1, &sa, nullptr);
  for (int s = 1; s <= segments; ++s) {
    Device d;
    if (!create(d, powermate)) return 1;
    const auto give_up = Clock::now() + std::chrono::seconds(90);
    while (!g_go && Clock::now() < give_up) d.service(20);
    if (!g_go) {
      std::fprintf(stderr, "uinput: no go-ahead (SIGUSR1)\n");
      destroy(d);
      return 3;
    }
    g_go = 0;
    int keys = 0, rel = 0;
    if (powermate) {
      const int steps = s == 1 ? 8 : 4;
      for (int i = 0; i < steps; ++i) {
        d.emit(EV_REL, REL_DIAL, 1);
        d.syn();
        ++rel;
        d.service(150);
      }
      if (s == segments) {  // after the replug: the button toggles the focus lock
        d.emit(EV_KEY, BTN_0, 1), d.syn(), d.service(80);
        d.emit(EV_KEY, BTN_0, 0), d.syn();
        keys += 2;
      }
    } else {
      d.emit(EV_KEY, KEY_A, 1), d.syn(), d.service(80);
      d.emit(EV_KEY, KEY_A, 0), d.syn();
      keys += 2;
    }
    d.service(600);  // the reader's view and the LED writes settle
    std::string led;
    for (int v : d.led) led += (led.empty() ? "" : ",") + std::to_string(v);
    std::printf("segment=%d sent_keys=%d sent_rel=%d seen_by_other_reader=%d led=%s\n", s, keys, rel, d.seen_by_reader,
                led.empty() ? "none" : led.c_str());
    std::fflush(stdout);
    destroy(d);
    if (s < segments) std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  }
  return 0;
}
