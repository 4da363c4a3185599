// Small helpers the harnesses share: a private scratch folder for the loaders that need real files, and a
// reader that takes structured values off the front of the fuzz input (running dry gives zeros).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace fdvr::fuzz {

// A folder of this process (created once, removed at exit), so parallel fuzz jobs never share files.
const std::string& scratch_dir();
// Writes `size` bytes to scratch_dir()/name and returns the path.
std::string write_scratch_file(const std::string& name, const void* data, std::size_t size);
// An empty sub-folder of scratch_dir() (emptied when it exists).
std::string fresh_scratch_subdir(const std::string& name);

// FOCUSDVR_FUZZ_VERBOSE=1: keep the programs' log output and print every InputError a harness swallows
// (to see why a seed is rejected).
bool verbose();
void note_rejected(const char* what);

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T take() {
    T value{};
    std::size_t n = std::min(sizeof(T), size_ - pos_);
    std::memcpy(&value, data_ + pos_, n);
    pos_ += n;
    return value;
  }
  // Up to `n` bytes (fewer at the end).
  std::string take_bytes(std::size_t n) {
    n = std::min(n, size_ - pos_);
    std::string out(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return out;
  }
  const std::uint8_t* rest() const { return data_ + pos_; }
  std::size_t remaining() const { return size_ - pos_; }
  bool empty() const { return pos_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace fdvr::fuzz
