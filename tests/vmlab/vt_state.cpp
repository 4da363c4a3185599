// Guest-side probe of the lab: the console state a kiosk must leave as it found it, printed as one line of
// key=value pairs for the guest scripts (no Python in the guest: it runs the host's root, which may have none).
//   vmlab-vt-state /dev/tty1   ->  kbmode=3 kdmode=0 active=1
// kbmode is KDGKBMODE (0 raw, 1 xlate, 2 mediumraw, 3 unicode, 4 off), kdmode KDGETMODE (0 text, 1 graphics),
// active the foreground VT (VT_GETSTATE).
#include <fcntl.h>
#include <linux/kd.h>
#include <linux/vt.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s /dev/ttyN\n", argv[0]);
    return 2;
  }
  const int fd = open(argv[1], O_RDONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "%s: %s\n", argv[1], std::strerror(errno));
    return 1;
  }
  int kb = -1, kd = -1;
  vt_stat st{};
  const bool ok = ioctl(fd, KDGKBMODE, &kb) == 0 && ioctl(fd, KDGETMODE, &kd) == 0 && ioctl(fd, VT_GETSTATE, &st) == 0;
  if (!ok) {
    std::fprintf(stderr, "%s: not a virtual terminal (%s)\n", argv[1], std::strerror(errno));
    return 1;
  }
  std::printf("kbmode=%d kdmode=%ld active=%u\n", kb, long(kd), unsigned(st.v_active));
  close(fd);
  return 0;
}
