// Small EGL helpers the backends share: error names, config choice, GLES 3 context creation.
#pragma once

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>

namespace fdvr {

std::string egl_error_name(EGLint error);
[[noreturn]] void throw_egl(const std::string& what);  // runtime_error with the last EGL error's name
bool egl_has_extension(EGLDisplay display, const char* name);  // EGL_NO_DISPLAY: client extensions

// A GLES 3 context on `display`; `surface_type` EGL_PBUFFER_BIT / EGL_WINDOW_BIT, or 0 for surfaceless.
// `native_visual` (GBM format) is matched when non-zero.
struct EglContext {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
  EGLContext context = EGL_NO_CONTEXT;
};
EglContext create_gles3_context(EGLDisplay display, EGLint surface_type, EGLint native_visual = 0);
std::string describe_egl_gl(EGLDisplay display);  // "EGL vendor x.y; GL renderer; GL version"

}  // namespace fdvr
