#include "vm_lab.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

extern char** environ;

namespace fdvr::vmlab {
namespace {

using Clock = std::chrono::steady_clock;

const std::string kCache = FOCUSDVR_VMLAB_CACHE;

// QEMU's human monitor over its unix socket: one command, then read up to the next "(qemu) " prompt.
class Monitor {
 public:
  explicit Monitor(const std::string& path) {
    fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      close(fd_);
      fd_ = -1;
      return;
    }
    read_prompt();
  }
  ~Monitor() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  std::string command(const std::string& cmd) {
    const std::string line = cmd + "\n";
    if (write(fd_, line.data(), line.size()) != ssize_t(line.size())) return "write failed";
    return read_prompt();
  }

 private:
  std::string read_prompt() {
    std::string got;
    char buf[4096];
    const auto end = Clock::now() + std::chrono::seconds(30);
    while (got.find("(qemu) ") == std::string::npos && Clock::now() < end) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n <= 0) break;
      got.append(buf, size_t(n));
    }
    return got;
  }
  int fd_ = -1;
};

std::vector<std::string> list_requests(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.rfind("req.", 0) == 0 && n.find(".tmp") == std::string::npos) names.push_back(n.substr(4));
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// One request file: monitor commands, one a line; "sleep SECONDS" waits between them.
void serve(Monitor& mon, const std::string& dir, const std::string& name, RunResult& r) {
  std::istringstream lines(read_text(dir + "/req." + name));
  std::string reply, line;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    r.requests.push_back(name + ": " + line);
    if (line.rfind("sleep ", 0) == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(std::atof(line.c_str() + 6)));
      continue;
    }
    reply += mon.command(line);
  }
  std::ofstream(dir + "/reply." + name) << reply;
  std::rename((dir + "/req." + name).c_str(), (dir + "/done." + name).c_str());
  std::ofstream(dir + "/ack." + name) << "ok\n";
}

}  // namespace

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::string field(const std::string& line, const std::string& key) {
  std::istringstream in(line);
  std::string w;
  while (in >> w)
    if (w.rfind(key + "=", 0) == 0) return w.substr(key.size() + 1);
  return "";
}

std::string describe_failed_run(const RunResult& r, double timeout_s) {
  std::ostringstream m;
  if (r.exit_code == -1000)
    m << "the guest ran past the suite's " << timeout_s << " s and was killed";
  else
    m << "the guest did not power off cleanly (QEMU exit " << r.exit_code << ")";
  m << "\nconsole:\n" << r.console << "\nfiles the guest wrote, oldest first:";
  std::vector<std::pair<std::int64_t, std::string>> files;
  if (DIR* d = opendir(r.out_dir.c_str())) {
    while (dirent* e = readdir(d)) {
      struct stat st;
      if (e->d_name[0] != '.' && stat((r.out_dir + "/" + e->d_name).c_str(), &st) == 0)
        files.emplace_back(std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec, e->d_name);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) m << " " << f.second;
  const std::string log = read_text(r.out_dir + "/kiosk.log");
  const std::size_t keep = 3000;
  m << "\nkiosk.log" << (log.size() > keep ? " (its end)" : "") << ":\n"
    << (log.size() > keep ? log.substr(log.size() - keep) : log);
  return m.str();
}

std::string unavailable_reason() {
  if (exists(kCache + "/ready")) return "";
  std::string why = read_text(kCache + "/skip-reason");
  while (!why.empty() && why.back() == '\n') why.pop_back();
  return why.empty() ? "the lab is not set up (ctest runs scripts/vmlab/setup.sh as the vmlab_setup test)" : why;
}

RunResult run_guest(const std::string& group, const std::string& guest_script, double timeout_s,
                    const std::vector<std::string>& env, const std::string& screen) {
  RunResult r;
  r.out_dir = kCache + "/runs/" + group;
  const std::string wipe = "rm -rf '" + r.out_dir + "' && mkdir -p '" + r.out_dir + "'";
  if (std::system(wipe.c_str()) != 0) return r;
  {
    std::ofstream e(r.out_dir + "/env.sh");
    e << "BUILD='" << FOCUSDVR_BUILD_DIR << "'\nSRC='" << FOCUSDVR_SOURCE_DIR << "'\nOUT='" << r.out_dir << "'\n";
    for (const std::string& v : env) e << v << "\n";
  }
  const std::string boot = std::string(FOCUSDVR_SOURCE_DIR) + "/scripts/vmlab/boot.sh";
  const std::string script = std::string(FOCUSDVR_SOURCE_DIR) + "/tests/vmlab/guest/" + guest_script;
  std::vector<std::string> args = {"/bin/bash", boot, kCache, r.out_dir, script, screen};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = r.out_dir + "/qemu.log";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const auto start = Clock::now();
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;

  std::unique_ptr<Monitor> mon;
  const auto end = start + std::chrono::duration<double>(timeout_s);
  int status = 0;
  bool exited = false;
  while (!exited) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    if (Clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.exit_code = -1000;
      break;
    }
    if (!mon || !mon->ok()) mon = std::make_unique<Monitor>(r.out_dir + "/monitor.sock");
    if (mon->ok())
      for (const std::string& name : list_requests(r.out_dir)) serve(*mon, r.out_dir, name, r);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  mon.reset();
  if (exited) r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  r.console = read_text(r.out_dir + "/console.log");
  return r;
}

}  // namespace fdvr::vmlab
