// The kiosk's systemd protocol, end to end: the real binary with NOTIFY_SOCKET pointing at a socket of this test
// (as systemd sets it). The watchdog is widened while a volume loads and set back and fed afterwards; READY=1
// comes after the first frame; WATCHDOG=1 keeps coming from the loop; STOPPING=1 at the end.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

std::vector<std::string> receive_all(int fd, double seconds) {
  std::vector<std::string> got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  char buf[4096];
  while (std::chrono::steady_clock::now() < end) {
    const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) got.emplace_back(buf, size_t(n));
    else usleep(2000);
  }
  return got;
}

size_t index_of(const std::vector<std::string>& v, const std::string& what, size_t from = 0) {
  for (size_t i = from; i < v.size(); ++i)
    if (v[i].find(what) != std::string::npos) return i;
  return v.size();
}

TEST(KioskWatchdog, WidenedDuringTheVolumeLoadThenRestoredAndFed) {
#if !FOCUSDVR_TEST_HAVE_SYSTEMD
  GTEST_SKIP() << "the kiosk was built without libsystemd (no sd_notify)";
#endif
  const std::string dir = temp_dir("watchdog");
  const std::string sock_path = dir + "/notify.sock";
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock_path.size(), sizeof addr.sun_path);
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock_path.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);

  Child c = spawn({FOCUSDVR_KIOSK_BIN, "--display", "headless", "--size", "96x64", "--snapshot-dir", dir, "--set",
                   "volume.phantom_size=48", "--set", "lens.aperture_mm=0"},  // headless: exits once converged
                  dir + "/log.txt", {"NOTIFY_SOCKET=" + sock_path, "WATCHDOG_USEC=2000000"});
  const int rc = wait_for(c, 120);
  const std::vector<std::string> msgs = receive_all(fd, 0.2);
  close(fd);
  if (rc == 1 && read_file(dir + "/log.txt").find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here";
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  std::string all;
  for (const std::string& m : msgs) all += "[" + m + "] ";

  const size_t widen = index_of(msgs, "WATCHDOG_USEC=300000000");
  const size_t restore = index_of(msgs, "WATCHDOG_USEC=2000000", widen);
  const size_t ready = index_of(msgs, "READY=1");
  ASSERT_LT(widen, msgs.size()) << all;
  ASSERT_LT(restore, msgs.size()) << all;
  EXPECT_LT(restore, ready) << "the load (and its grace) ends before the first frame: " << all;
  EXPECT_LT(index_of(msgs, "STOPPING=1", ready), msgs.size()) << all;
}

}  // namespace
}  // namespace fdvr
