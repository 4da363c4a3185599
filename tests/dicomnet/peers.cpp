#include "peers.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fdvr::test {

int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(s);
  return ntohs(a.sin_port);
}

std::string find_program(const std::string& name) {
  for (const char* dir : {"/usr/bin", "/usr/sbin", "/usr/local/bin", "/bin", "/sbin"}) {
    const std::string p = std::string(dir) + "/" + name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

std::string http(int port, const std::string& method, const std::string& path, const std::string& body,
                 int* status) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(std::uint16_t(port));
  if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(s);
    if (status) *status = 0;
    return {};
  }
  std::string req = method + " " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  for (std::size_t at = 0; at < req.size();) {
    const ssize_t w = ::send(s, req.data() + at, req.size() - at, MSG_NOSIGNAL);
    if (w <= 0) break;
    at += std::size_t(w);
  }
  std::string resp;
  char buf[65536];
  for (;;) {
    const ssize_t r = ::recv(s, buf, sizeof buf, 0);
    if (r <= 0) break;
    resp.append(buf, std::size_t(r));
  }
  ::close(s);
  if (status) *status = resp.size() > 12 ? std::atoi(resp.c_str() + 9) : 0;
  const auto head_end = resp.find("\r\n\r\n");
  return head_end == std::string::npos ? std::string() : resp.substr(head_end + 4);
}

Orthanc::Orthanc(const std::string& dir, const std::vector<Modality>& modalities) {
  const std::string exe = find_program("Orthanc");
  if (exe.empty()) return;
  dicom_port_ = free_port();
  http_port_ = free_port();
  std::filesystem::create_directories(dir + "/db");
  std::ostringstream m;
  for (std::size_t i = 0; i < modalities.size(); ++i)
    m << (i ? ", " : "") << "\"" << modalities[i].name << "\": [\"" << modalities[i].ae << "\", \"127.0.0.1\", "
      << modalities[i].port << "]";
  // Loopback only, no authentication, no plugins, one job at a time (the tests run on 2 cores). Orthanc 1.10 listens
  // on every interface and has no bind address, so both servers refuse other hosts instead: the HTTP server takes
  // local clients only, and the DICOM server only the modalities listed here (all at 127.0.0.1), checked by host.
  std::ofstream(dir + "/orthanc.json") << "{\n"
      << "  \"Name\": \"focusdvr-test\", \"StorageDirectory\": \"" << dir << "/db\", \"IndexDirectory\": \"" << dir
      << "/db\",\n  \"HttpServerEnabled\": true, \"HttpPort\": " << http_port_
      << ", \"RemoteAccessAllowed\": false, \"AuthenticationEnabled\": false,\n"
      << "  \"DicomServerEnabled\": true, \"DicomAet\": \"ORTHANC\", \"DicomPort\": " << dicom_port_
      << ", \"DicomCheckCalledAet\": false,\n  \"DicomModalities\": {" << m.str() << "},\n"
      << "  \"DicomAlwaysAllowStore\": false, \"DicomAlwaysAllowEcho\": false, \"DicomCheckModalityHost\": true,\n"
      << "  \"UnknownSopClassAccepted\": true,\n"
      << "  \"Plugins\": [], \"ConcurrentJobs\": 1, \"HttpThreadsCount\": 4, \"StorageCompression\": false,\n"
      << "  \"DicomScuTimeout\": 10, \"DicomScpTimeout\": 10, \"SaveJobs\": false\n}\n";
  log_path_ = dir + "/orthanc.log";
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(exe.c_str(), exe.c_str(), (dir + "/orthanc.json").c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Ready when its REST API answers (a few seconds at most on this machine).
  for (int i = 0; i < 300; ++i) {
    int st = 0;
    http(http_port_, "GET", "/system", {}, &st);
    if (st == 200) return;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

Orthanc::~Orthanc() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
}

std::string Orthanc::upload(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  int st = 0;
  const std::string body = http(http_port_, "POST", "/instances", s.str(), &st);
  if (st != 200) throw std::runtime_error("Orthanc upload of " + file + ": HTTP " + std::to_string(st) + " " + body);
  const auto at = body.find("\"ID\"");
  const auto q1 = body.find('"', body.find(':', at) + 1), q2 = body.find('"', q1 + 1);
  return body.substr(q1 + 1, q2 - q1 - 1);
}

std::string Orthanc::study_id(const std::string& study_uid) {
  int st = 0;
  const std::string body = http(http_port_, "POST", "/tools/lookup", study_uid, &st);
  const auto at = body.find("\"ID\"");
  if (at == std::string::npos) return {};
  const auto q1 = body.find('"', body.find(':', at) + 1), q2 = body.find('"', q1 + 1);
  return body.substr(q1 + 1, q2 - q1 - 1);
}

int Orthanc::push(const std::string& modality, const std::string& resource_id, std::string* body) {
  int st = 0;
  const std::string b = http(http_port_, "POST", "/modalities/" + modality + "/store", "\"" + resource_id + "\"", &st);
  if (body) *body = b;
  return st;
}

int run_command(const std::string& cmd, std::string* output) {
  std::string full = cmd + " 2>&1";
  FILE* p = ::popen(full.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::string out;
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace fdvr::test
