// Helpers shared by the io tests: temporary folders, the shared scans, catching InputError messages,
// trilinear sampling of a volume, and capturing log warnings.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kernels/volume.h"

namespace fdvr::test {

// A fresh folder under the system temp folder, removed with its content at the end of the test.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

std::string shared_data(const std::string& relative);  // FOCUSDVR_SHARED_DATA/relative
bool shared_data_present(const std::string& relative);
std::string dicom_series_dir();                          // the tilted GE head series

// Runs f, which must throw InputError; returns its message ("" plus a test failure when it did not throw).
std::string input_error_message(const std::function<void()>& f);

// Trilinear sample at continuous voxel index (i, j, k); false outside [0, dims-1].
bool sample_trilinear(const Volume& v, Vec3 index, float& out);

// Collects the messages logged through spdlog's default logger while alive.
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  std::string text() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdvr::test
