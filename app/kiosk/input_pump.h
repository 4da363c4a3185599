// Input stamped when it happens, also while a frame renders. The window backend (GLFW) stamps an event when
// the loop polls for it; a CPU frame takes seconds, so a key pressed early in a frame was stamped at its end
// (a reader study's answer times grew by up to a frame). The pump runs the frame's slow work (the renderer)
// on a worker thread and meanwhile keeps polling the display on the calling thread (GLFW must be polled
// from the main thread) every `poll_ms`; the events wait in order until the loop takes them.
//
// One persistent worker: the CPU renderer's OpenMP team then belongs to one thread for the kiosk's life
// (a new thread per frame would start a new team each frame). The CUDA runtime's primary context is
// current on any thread of the process. GL calls stay on the calling thread.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "platform/display/display.h"

namespace fdvr {

class InputPump {
 public:
  explicit InputPump(double poll_ms = 2.0);
  ~InputPump();
  InputPump(const InputPump&) = delete;
  InputPump& operator=(const InputPump&) = delete;

  // Runs `work` on the worker while polling `display` here; rethrows what `work` threw.
  void run(Display& display, const std::function<void()>& work);
  // The events polled during run() (oldest first), then whatever the display has now.
  std::vector<UiEvent> take(Display& display);
  // How many events run() polled while work ran (the log's and tests' evidence that stamps were early).
  long events_during_work() const { return during_work_; }

 private:
  void worker_loop();

  double poll_ms_;
  std::vector<UiEvent> pending_;
  long during_work_ = 0;
  std::mutex m_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool has_job_ = false, done_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace fdvr
