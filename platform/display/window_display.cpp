// Window: GLFW with an EGL-created GLES 3 context (the same API the KMS and headless backends use), windowed
// or full screen on the primary monitor, swap interval 1 so presents follow the monitor's refresh (no tearing).
#include <GLFW/glfw3.h>

#include <stdexcept>

#include "display_backends.h"
#include "platform/os/monotonic_clock.h"

namespace fdvr {

namespace {

int mods_of(int glfw_mods) {
  return (glfw_mods & GLFW_MOD_SHIFT ? keys::ModShift : 0) | (glfw_mods & GLFW_MOD_CONTROL ? keys::ModControl : 0) |
         (glfw_mods & GLFW_MOD_ALT ? keys::ModAlt : 0);
}

class WindowDisplay final : public Display {
 public:
  explicit WindowDisplay(const DisplayOptions& o) {
    if (!glfwInit()) throw std::runtime_error("window display: GLFW could not start (no X or Wayland display?)");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_ES_API);
    glfwWindowHint(GLFW_CONTEXT_CREATION_API, GLFW_EGL_CONTEXT_API);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
    GLFWmonitor* monitor = o.fullscreen ? glfwGetPrimaryMonitor() : nullptr;
    int w = o.width, h = o.height;
    if (monitor) {
      const GLFWvidmode* mode = glfwGetVideoMode(monitor);
      w = mode->width;
      h = mode->height;
      glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
    }
    window_ = glfwCreateWindow(w, h, o.title.c_str(), monitor, nullptr);
    if (!window_) {
      const char* msg = nullptr;
      glfwGetError(&msg);
      glfwTerminate();
      throw std::runtime_error(std::string("window display: no GLES 3 window through EGL: ") + (msg ? msg : "unknown error"));
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* win, int key, int, int action, int mods) {
      auto* self = static_cast<WindowDisplay*>(glfwGetWindowUserPointer(win));
      UiEvent e{action == GLFW_PRESS ? UiEvent::KeyDown : action == GLFW_REPEAT ? UiEvent::KeyRepeat : UiEvent::KeyUp};
      e.key = key;
      e.mods = mods_of(mods);
      self->push(e);
    });
    glfwSetCharCallback(window_, [](GLFWwindow* win, unsigned int codepoint) {
      UiEvent e{UiEvent::Text};
      e.text = char32_t(codepoint);
      static_cast<WindowDisplay*>(glfwGetWindowUserPointer(win))->push(e);
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* win, int button, int action, int mods) {
      auto* self = static_cast<WindowDisplay*>(glfwGetWindowUserPointer(win));
      UiEvent e{action == GLFW_PRESS ? UiEvent::ButtonDown : UiEvent::ButtonUp};
      e.key = button == GLFW_MOUSE_BUTTON_LEFT ? 0 : button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : 2;
      e.mods = mods_of(mods);
      self->push(e);
    });
    glfwSetCursorPosCallback(window_, [](GLFWwindow* win, double, double) {
      static_cast<WindowDisplay*>(glfwGetWindowUserPointer(win))->push(UiEvent{UiEvent::PointerMove});
    });
    glfwSetScrollCallback(window_, [](GLFWwindow* win, double dx, double dy) {
      UiEvent e{UiEvent::Scroll};
      auto* self = static_cast<WindowDisplay*>(glfwGetWindowUserPointer(win));
      self->push(e, dx, dy);
    });
  }
  ~WindowDisplay() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  DisplayKind kind() const override { return DisplayKind::Window; }
  int width() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  int height() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }
  void present() override { glfwSwapBuffers(window_); }
  std::vector<UiEvent> poll_events() override {
    glfwPollEvents();
    return take();
  }
  void wait_events(double timeout_s) override { glfwWaitEventsTimeout(timeout_s > 0 ? timeout_s : 0.0); }
  std::string describe() const override {
    std::string s = "window " + std::to_string(width()) + "x" + std::to_string(height()) + " (GLFW " +
                    glfwGetVersionString() + ", EGL context); GL ";
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return s + (r ? r : "?") + "; " + (v ? v : "?");
  }

 private:
  void push(UiEvent e, double sx = 0, double sy = 0) {
    e.time_ns = monotonic_now_ns();
    if (e.type == UiEvent::Scroll) {
      e.x = sx;
      e.y = sy;
    } else {
      // Pointer positions in framebuffer pixels (HiDPI windows have more pixels than screen coordinates).
      double cx, cy;
      glfwGetCursorPos(window_, &cx, &cy);
      int ww, wh, fw, fh;
      glfwGetWindowSize(window_, &ww, &wh);
      glfwGetFramebufferSize(window_, &fw, &fh);
      e.x = ww > 0 ? cx * fw / ww : cx;
      e.y = wh > 0 ? cy * fh / wh : cy;
    }
    events_.push_back(e);
  }
  std::vector<UiEvent> take() {
    std::vector<UiEvent> out;
    out.swap(events_);
    if (glfwWindowShouldClose(window_)) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      UiEvent e{UiEvent::CloseRequest};
      e.time_ns = monotonic_now_ns();
      out.push_back(e);
    }
    return out;
  }
  GLFWwindow* window_ = nullptr;
  std::vector<UiEvent> events_;
};

}  // namespace

std::unique_ptr<Display> open_window_display(const DisplayOptions& o) { return std::make_unique<WindowDisplay>(o); }

}  // namespace fdvr
