// Runs untrusted-input work (a third-party decoder) in a forked child process that streams its results back
// through a pipe, so that whatever the decoder does on a hostile file (an assert() that aborts, a segfault, an
// endless loop, a huge allocation from a corrupt length) ends the child, never the kiosk. The parent gets each
// message as it arrives and, at the end, how the child ended.
//
// The child is a fork of a possibly multi-threaded program, so its work must only use the calling thread and
// plain allocation: no OpenMP, no logging (another thread may have held the logger's lock at fork time), no
// GPU. The child exits with _exit, so no static destructor or atexit handler of the parent runs there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace fdvr {

// Packs message payloads (parent and child are the same program on the same machine: native byte order).
class Bytes {
 public:
  template <typename T>
  Bytes& put(const T& v) {
    data_.append(reinterpret_cast<const char*>(&v), sizeof(T));
    return *this;
  }
  Bytes& put_string(std::string_view s) {
    put(std::uint64_t(s.size()));
    data_.append(s);
    return *this;
  }
  template <typename T>
  Bytes& put_array(const T* v, std::size_t n) {
    put(std::uint64_t(n));
    if (n) data_.append(reinterpret_cast<const char*>(v), n * sizeof(T));
    return *this;
  }
  std::string_view view() const { return data_; }

 private:
  std::string data_;
};

// Reads what Bytes packed; a short payload throws std::runtime_error (a bug, never bad input: the child is ours).
class BytesReader {
 public:
  explicit BytesReader(std::string_view s) : s_(s) {}
  template <typename T>
  T get() {
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    return std::string(take(n), n);
  }
  template <typename T>
  std::vector<T> get_array() {
    const auto n = get<std::uint64_t>();
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), take(n * sizeof(T)), n * sizeof(T));
    return v;
  }

 private:
  const char* take(std::size_t n);
  std::string_view s_;
  std::size_t at_ = 0;
};

// The child's side: send a message (a one-byte kind chosen by the caller and a payload).
class ChildChannel {
 public:
  explicit ChildChannel(int fd) : fd_(fd) {}
  void send(char kind, std::string_view payload = {});

 private:
  int fd_;
};

struct IsolationLimits {
  double idle_timeout_s = 30;  // the child is killed when no message arrives for this long
  // Address space the child may add to what it inherits (RLIMIT_AS); allocations beyond fail in the child.
  std::size_t extra_address_space = std::size_t(1) << 30;
};

struct ChildOutcome {
  bool finished = false;  // the work returned normally
  std::string error;      // the work threw: its message
  std::string death;      // otherwise how the child ended: "killed by signal 6 (Aborted)", "stopped: no progress ..."
};

// Forks; the child runs work(channel) and exits. The parent calls on_message(kind, payload) for every message
// (in order) and returns the outcome once the child is gone. When on_message throws, the child is killed and
// the exception propagates. Throws InputError when no child process can be started.
ChildOutcome run_isolated(const std::function<void(ChildChannel&)>& work,
                          const std::function<void(char kind, std::string_view payload)>& on_message,
                          const IsolationLimits& limits = {});

}  // namespace fdvr
