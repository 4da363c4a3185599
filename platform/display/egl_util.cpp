#include "egl_util.h"

#include <GLES3/gl3.h>

#include <cstring>
#include <stdexcept>
#include <vector>

namespace fdvr {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    default: return "EGL error " + std::to_string(e);
  }
}

void throw_egl(const std::string& what) { throw std::runtime_error(what + " (" + egl_error_name(eglGetError()) + ")"); }

bool egl_has_extension(EGLDisplay display, const char* name) {
  const char* list = eglQueryString(display, EGL_EXTENSIONS);
  if (!list) {
    eglGetError();  // clear EGL_BAD_DISPLAY from a query without client-extension support
    return false;
  }
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

EglContext create_gles3_context(EGLDisplay display, EGLint surface_type, EGLint native_visual) {
  EglContext c;
  c.display = display;
  if (!eglBindAPI(EGL_OPENGL_ES_API)) throw_egl("eglBindAPI(GLES)");
  std::vector<EGLint> attrs = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                               EGL_BLUE_SIZE, 8};
  if (surface_type) attrs.insert(attrs.end(), {EGL_SURFACE_TYPE, surface_type});
  attrs.push_back(EGL_NONE);
  EGLint count = 0;
  if (!eglChooseConfig(display, attrs.data(), nullptr, 0, &count) || count == 0) {
    if (surface_type) throw_egl("no EGL config with GLES 3 and the needed surface type");
  }
  std::vector<EGLConfig> configs(size_t(count > 0 ? count : 0));
  if (count > 0) eglChooseConfig(display, attrs.data(), configs.data(), count, &count);
  c.config = count > 0 ? configs[0] : nullptr;
  if (native_visual) {
    bool found = false;
    for (EGLConfig cfg : configs) {
      EGLint id = 0;
      if (eglGetConfigAttrib(display, cfg, EGL_NATIVE_VISUAL_ID, &id) && id == native_visual) {
        c.config = cfg;
        found = true;
        break;
      }
    }
    if (!found) throw std::runtime_error("no EGL config matches the scan-out buffer format");
  }
  const EGLint ctx_attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  c.context = eglCreateContext(display, c.config, EGL_NO_CONTEXT, ctx_attrs);
  if (c.context == EGL_NO_CONTEXT) throw_egl("eglCreateContext(GLES 3)");
  return c;
}

std::string describe_egl_gl(EGLDisplay display) {
  auto s = [](const GLubyte* v) { return v ? std::string(reinterpret_cast<const char*>(v)) : std::string("?"); };
  const char* vendor = eglQueryString(display, EGL_VENDOR);
  const char* version = eglQueryString(display, EGL_VERSION);
  return std::string("EGL ") + (vendor ? vendor : "?") + " " + (version ? version : "?") + "; GL " +
         s(glGetString(GL_RENDERER)) + "; " + s(glGetString(GL_VERSION));
}

}  // namespace fdvr
