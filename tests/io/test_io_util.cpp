#include "test_io_util.h"

#include <gtest/gtest.h>
#include <random>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "platform/error.h"

namespace fdvr::test {

TempDir::TempDir() {
  std::random_device rd;
  auto base = std::filesystem::temp_directory_path();
  for (;;) {
    path_ = base / ("focusdvr-io-" + std::to_string(rd()));
    if (std::filesystem::create_directory(path_)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string shared_data(const std::string& relative) { return std::string(FOCUSDVR_SHARED_DATA) + "/" + relative; }
bool shared_data_present(const std::string& relative) { return std::filesystem::exists(shared_data(relative)); }
std::string dicom_series_dir() { return shared_data("dicom/ct-head-ge-tilt"); }

std::string input_error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

bool sample_trilinear(const Volume& v, Vec3 p, float& out) {
  const float eps = 1e-4f;
  if (p.x < -eps || p.y < -eps || p.z < -eps || p.x > v.dims.x - 1 + eps || p.y > v.dims.y - 1 + eps ||
      p.z > v.dims.z - 1 + eps)
    return false;
  int i0[3], i1[3];
  float f[3];
  int dims[3] = {v.dims.x, v.dims.y, v.dims.z};
  for (int a = 0; a < 3; ++a) {
    float c = clampf(p[a], 0.f, float(dims[a] - 1));
    i0[a] = std::min(int(c), dims[a] - 1);
    i1[a] = std::min(i0[a] + 1, dims[a] - 1);
    f[a] = c - i0[a];
  }
  double acc = 0;
  for (int corner = 0; corner < 8; ++corner) {
    int i = corner & 1 ? i1[0] : i0[0], j = corner & 2 ? i1[1] : i0[1], k = corner & 4 ? i1[2] : i0[2];
    double w = (corner & 1 ? f[0] : 1 - f[0]) * (corner & 2 ? f[1] : 1 - f[1]) * (corner & 4 ? f[2] : 1 - f[2]);
    acc += w * v.at(i, j, k);
  }
  out = float(acc);
  return true;
}

struct LogCapture::Impl {
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256);
};

LogCapture::LogCapture() : impl_(std::make_unique<Impl>()) { spdlog::default_logger()->sinks().push_back(impl_->sink); }

LogCapture::~LogCapture() {
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), impl_->sink), sinks.end());
}

std::string LogCapture::text() const {
  std::string all;
  for (const auto& line : impl_->sink->last_formatted()) all += line;
  return all;
}

}  // namespace fdvr::test
