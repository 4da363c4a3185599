// Headless: an EGL context without any window system, drawing into an FBO. On NVIDIA it comes from the EGL
// device platform (EGL_EXT_platform_device, a real GPU without X); elsewhere from Mesa's surfaceless platform
// (EGL_MESA_platform_surfaceless, llvmpipe in CI). FOCUSDVR_EGL_PLATFORM=device|surfaceless forces one.
#include <GLES3/gl3.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "display_backends.h"
#include "egl_util.h"

namespace fdvr {

namespace {

EGLDisplay try_device_platform(bool allow_software, std::string* which) {
  if (!egl_has_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device")) return EGL_NO_DISPLAY;
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_platform = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!query_devices || !get_platform) return EGL_NO_DISPLAY;
  EGLDeviceEXT devices[16];
  EGLint n = 0;
  if (!query_devices(16, devices, &n)) return EGL_NO_DISPLAY;
  for (EGLint i = 0; i < n; ++i) {
    const char* ext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
    const bool software = ext && std::strstr(ext, "EGL_MESA_device_software");
    if (software && !allow_software) continue;
    EGLDisplay d = get_platform(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    EGLint major = 0, minor = 0;
    if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) {
      *which = std::string("EGL device platform, device ") + std::to_string(i) + (software ? " (software)" : "");
      return d;
    }
  }
  return EGL_NO_DISPLAY;
}

EGLDisplay try_surfaceless(std::string* which) {
  if (!egl_has_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
  auto get_platform = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform) return EGL_NO_DISPLAY;
  EGLDisplay d = get_platform(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) return EGL_NO_DISPLAY;
  *which = "Mesa surfaceless platform";
  return d;
}

class HeadlessDisplay final : public Display {
 public:
  explicit HeadlessDisplay(const DisplayOptions& o) : w_(o.width), h_(o.height) {
    const char* force = std::getenv("FOCUSDVR_EGL_PLATFORM");
    const std::string f = force ? force : "";
    EGLDisplay d = EGL_NO_DISPLAY;
    if (f.empty() || f == "device") d = try_device_platform(false, &which_);
    if (d == EGL_NO_DISPLAY && f != "device") d = try_surfaceless(&which_);
    if (d == EGL_NO_DISPLAY) d = try_device_platform(true, &which_);
    if (d == EGL_NO_DISPLAY)
      throw std::runtime_error("headless display: neither the EGL device platform nor Mesa's surfaceless platform is available");
    // A pbuffer only when the implementation cannot make a context current without a surface.
    const bool surfaceless_ctx = egl_has_extension(d, "EGL_KHR_surfaceless_context");
    ctx_ = create_gles3_context(d, surfaceless_ctx ? 0 : EGL_PBUFFER_BIT);
    if (!surfaceless_ctx) {
      const EGLint pb[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
      surface_ = eglCreatePbufferSurface(d, ctx_.config, pb);
      if (surface_ == EGL_NO_SURFACE) throw_egl("eglCreatePbufferSurface");
    }
    if (!eglMakeCurrent(d, surface_, surface_, ctx_.context)) throw_egl("eglMakeCurrent (headless)");
    glGenRenderbuffers(1, &color_);
    glBindRenderbuffer(GL_RENDERBUFFER, color_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w_, h_);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("headless display: the off-screen framebuffer is incomplete");
  }
  ~HeadlessDisplay() override {
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(1, &color_);
    eglMakeCurrent(ctx_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surface_ != EGL_NO_SURFACE) eglDestroySurface(ctx_.display, surface_);
    eglDestroyContext(ctx_.display, ctx_.context);
    eglTerminate(ctx_.display);
  }
  DisplayKind kind() const override { return DisplayKind::Headless; }
  int width() const override { return w_; }
  int height() const override { return h_; }
  unsigned framebuffer() const override { return fbo_; }
  void present() override { glFinish(); }
  std::vector<UiEvent> poll_events() override { return {}; }
  void wait_events(double timeout_s) override {
    if (timeout_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
  }
  std::string describe() const override {
    return "headless " + std::to_string(w_) + "x" + std::to_string(h_) + " via " + which_ + "; " +
           describe_egl_gl(ctx_.display);
  }

 private:
  int w_, h_;
  std::string which_;
  EglContext ctx_;
  EGLSurface surface_ = EGL_NO_SURFACE;
  GLuint fbo_ = 0, color_ = 0;
};

}  // namespace

std::unique_ptr<Display> open_headless_display(const DisplayOptions& o) { return std::make_unique<HeadlessDisplay>(o); }

}  // namespace fdvr
