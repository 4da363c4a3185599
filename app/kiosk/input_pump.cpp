#include "input_pump.h"

#include <chrono>

namespace fdvr {

InputPump::InputPump(double poll_ms) : poll_ms_(poll_ms), worker_([this] { worker_loop(); }) {}

InputPump::~InputPump() {
  {
    std::lock_guard<std::mutex> l(m_);
    quit_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void InputPump::worker_loop() {
  std::unique_lock<std::mutex> l(m_);
  for (;;) {
    cv_.wait(l, [this] { return quit_ || has_job_; });
    if (quit_) return;
    std::function<void()> job = std::move(job_);
    has_job_ = false;
    l.unlock();
    std::exception_ptr err;
    try {
      job();
    } catch (...) {
      err = std::current_exception();
    }
    l.lock();
    error_ = err;
    done_ = true;
    cv_.notify_all();
  }
}

void InputPump::run(Display& display, const std::function<void()>& work) {
  {
    std::lock_guard<std::mutex> l(m_);
    job_ = work;
    has_job_ = true;
    done_ = false;
    error_ = nullptr;
  }
  cv_.notify_all();
  const auto period = std::chrono::microseconds(std::int64_t(poll_ms_ * 1000));
  std::unique_lock<std::mutex> l(m_);
  while (!cv_.wait_for(l, period, [this] { return done_; })) {
    l.unlock();
    std::vector<UiEvent> got = display.poll_events();
    during_work_ += long(got.size());
    pending_.insert(pending_.end(), got.begin(), got.end());
    l.lock();
  }
  if (error_) std::rethrow_exception(error_);
}

std::vector<UiEvent> InputPump::take(Display& display) {
  std::vector<UiEvent> out;
  out.swap(pending_);
  std::vector<UiEvent> now = display.poll_events();
  out.insert(out.end(), now.begin(), now.end());
  return out;
}

}  // namespace fdvr
