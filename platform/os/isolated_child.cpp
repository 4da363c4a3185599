#include "platform/os/isolated_child.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>

#include "platform/error.h"

// Under a sanitizer or libFuzzer, their death callback would treat the child's expected end (a decoder that
// runs out of its address-space limit, an abort) as the fuzz target crashing and save a crash input. The child
// clears it; without a sanitizer runtime the weak symbol is null and nothing happens.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace fdvr {
namespace {

// The frame of every message: kind, then payload length, then payload. Kinds below ' ' are the framework's.
constexpr char kFinished = 1, kFailed = 2;

void write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) _exit(3);  // the parent is gone: nothing to report to
    p += w, n -= std::size_t(w);
  }
}

std::size_t inherited_address_space() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  unsigned long pages = 0;
  if (f) {
    if (std::fscanf(f, "%lu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  return std::size_t(pages) * std::size_t(sysconf(_SC_PAGESIZE));
}

[[noreturn]] void child_main(int fd, pid_t parent, const std::function<void(ChildChannel&)>& work,
                             const IsolationLimits& limits) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // a child must not outlive a killed kiosk
  if (getppid() != parent) _exit(4);
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGPIPE, SIGTERM, SIGHUP, SIGINT})
    signal(sig, SIG_DFL);  // the parent's crash reporters and quit flags are not the child's
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(nullptr);
  rlimit no_core{0, 0};
  setrlimit(RLIMIT_CORE, &no_core);  // an expected abort in a decoder is no crash of ours to keep
  const std::size_t vm = inherited_address_space();
  if (vm > 0) {
    rlimit as{vm + limits.extra_address_space, vm + limits.extra_address_space};
    setrlimit(RLIMIT_AS, &as);
  }
  ChildChannel channel(fd);
  try {
    work(channel);
    channel.send(kFinished);
  } catch (const std::exception& e) {
    channel.send(kFailed, e.what());
  } catch (...) {
    channel.send(kFailed, "unknown error");
  }
  _exit(0);
}

bool read_exact(int fd, char* p, std::size_t n, double timeout_s, bool& timed_out) {
  using clock = std::chrono::steady_clock;
  auto deadline = clock::now() + std::chrono::duration<double>(timeout_s);
  while (n > 0) {
    const double left = std::chrono::duration<double>(deadline - clock::now()).count();
    if (left <= 0) return timed_out = true, false;
    pollfd pfd{fd, POLLIN, 0};
    const int r = ::poll(&pfd, 1, int(left * 1000) + 1);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;  // the deadline check above decides
    if (r < 0) return false;
    const ssize_t got = ::read(fd, p, n);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;  // the child closed the pipe: it ended
    p += got, n -= std::size_t(got);
    deadline = clock::now() + std::chrono::duration<double>(timeout_s);  // progress restarts the clock
  }
  return true;
}

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = strsignal(sig);
    return "killed by signal " + std::to_string(sig) + " (" + (name ? name : "?") + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status)) + " before finishing";
  return "ended in an unknown way";
}

}  // namespace

const char* BytesReader::take(std::size_t n) {
  if (n > s_.size() - at_) throw std::runtime_error("isolated child: short message");
  const char* p = s_.data() + at_;
  at_ += n;
  return p;
}

void ChildChannel::send(char kind, std::string_view payload) {
  const std::uint64_t n = payload.size();
  char head[1 + sizeof n];
  head[0] = kind;
  std::memcpy(head + 1, &n, sizeof n);
  write_all(fd_, head, sizeof head);
  write_all(fd_, payload.data(), payload.size());
}

ChildOutcome run_isolated(const std::function<void(ChildChannel&)>& work,
                          const std::function<void(char kind, std::string_view payload)>& on_message,
                          const IsolationLimits& limits) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    throw InputError(std::string("cannot start the isolated decoder: pipe: ") + std::strerror(errno));
  fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);  // best effort: fewer wake-ups for slice-sized messages
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]), close(fds[1]);
    throw InputError(std::string("cannot start the isolated decoder: fork: ") + std::strerror(errno));
  }
  if (child == 0) {
    close(fds[0]);
    child_main(fds[1], parent, work, limits);
  }
  close(fds[1]);
  auto reap = [&](bool kill_it) {
    if (kill_it) ::kill(child, SIGKILL);
    int status = 0;
    while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    close(fds[0]);
    return status;
  };
  ChildOutcome out;
  std::string payload;
  for (;;) {
    char head[1 + sizeof(std::uint64_t)];
    bool timed_out = false;
    if (!read_exact(fds[0], head, sizeof head, limits.idle_timeout_s, timed_out)) {
      const int status = reap(timed_out);
      if (timed_out) {
        char secs[32];
        std::snprintf(secs, sizeof secs, "%.0f", limits.idle_timeout_s);
        out.death = std::string("stopped: no progress for ") + secs + " s";
      } else {
        out.death = describe_status(status);
      }
      return out;
    }
    std::uint64_t n;
    std::memcpy(&n, head + 1, sizeof n);
    payload.resize(n);
    if (n && !read_exact(fds[0], payload.data(), n, limits.idle_timeout_s, timed_out)) {
      const int status = reap(timed_out);
      out.death = timed_out ? "stopped: no progress inside a message" : describe_status(status);
      return out;
    }
    if (head[0] == kFinished || head[0] == kFailed) {
      reap(false);
      if (head[0] == kFinished) out.finished = true;
      else out.error = payload;
      return out;
    }
    try {
      on_message(head[0], payload);
    } catch (...) {
      reap(true);
      throw;
    }
  }
}

}  // namespace fdvr
