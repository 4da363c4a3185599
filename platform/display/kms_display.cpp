// KMS: full screen without X or Wayland. DRM picks the connector and mode (kms_select.h), GBM allocates
// scan-out buffers, EGL (platform GBM) renders into them, and every present() is a page flip that completes
// at vblank: the next frame waits for the flip event, so frames are paced to the display and never tear.
// Keyboard and knobs reach the kiosk through the input hub (evdev), not through this backend; the console's own
// keyboard handling is switched off while the kiosk runs (console_lock.h).
#include <fcntl.h>
#include <gbm.h>
#include <poll.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <GLES3/gl3.h>

#include <cerrno>
#include <cstring>
#include <glob.h>
#include <stdexcept>

#include "console_lock.h"
#include "display_backends.h"
#include "egl_util.h"
#include "kms_select.h"
#include "platform/error.h"

namespace fdvr {

namespace {

const char* connector_type_name(uint32_t type) {
  switch (type) {
    case DRM_MODE_CONNECTOR_VGA: return "VGA";
    case DRM_MODE_CONNECTOR_DVII: return "DVI-I";
    case DRM_MODE_CONNECTOR_DVID: return "DVI-D";
    case DRM_MODE_CONNECTOR_DisplayPort: return "DP";
    case DRM_MODE_CONNECTOR_HDMIA: return "HDMI-A";
    case DRM_MODE_CONNECTOR_HDMIB: return "HDMI-B";
    case DRM_MODE_CONNECTOR_eDP: return "eDP";
    case DRM_MODE_CONNECTOR_VIRTUAL: return "Virtual";
    case DRM_MODE_CONNECTOR_DSI: return "DSI";
    case DRM_MODE_CONNECTOR_LVDS: return "LVDS";
    default: return "Unknown";
  }
}

double refresh_of(const drmModeModeInfo& m) {
  if (!m.htotal || !m.vtotal) return m.vrefresh;
  return double(m.clock) * 1000.0 / (double(m.htotal) * double(m.vtotal));
}

// The card's connectors as plain data for kms_select.
std::vector<KmsConnector> list_connectors(int fd, drmModeRes* res) {
  std::vector<KmsConnector> out;
  for (int i = 0; i < res->count_connectors; ++i) {
    drmModeConnector* c = drmModeGetConnector(fd, res->connectors[i]);
    if (!c) continue;
    KmsConnector k;
    k.id = c->connector_id;
    k.name = std::string(connector_type_name(c->connector_type)) + "-" + std::to_string(c->connector_type_id);
    k.connected = c->connection == DRM_MODE_CONNECTED;
    for (int m = 0; m < c->count_modes; ++m)
      k.modes.push_back({c->modes[m].hdisplay, c->modes[m].vdisplay, refresh_of(c->modes[m]),
                         (c->modes[m].type & DRM_MODE_TYPE_PREFERRED) != 0, m});
    drmModeFreeConnector(c);
    out.push_back(std::move(k));
  }
  return out;
}

std::vector<std::string> candidate_cards(const DisplayOptions& o) {
  if (!o.kms_card.empty()) return {o.kms_card};
  std::vector<std::string> cards;
  glob_t g{};
  if (glob("/dev/dri/card*", 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) cards.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  return cards;
}

struct Framebuffer {
  uint32_t id = 0;
};

void destroy_fb(gbm_bo* bo, void* data) {
  auto* fb = static_cast<Framebuffer*>(data);
  int fd = gbm_device_get_fd(gbm_bo_get_device(bo));
  if (fb->id) drmModeRmFB(fd, fb->id);
  delete fb;
}

class KmsDisplay final : public Display {
 public:
  explicit KmsDisplay(const DisplayOptions& o) {
    std::string tried;
    for (const std::string& card : candidate_cards(o)) {
      int fd = open(card.c_str(), O_RDWR | O_CLOEXEC);
      if (fd < 0) {
        tried += card + ": " + std::strerror(errno) + "; ";
        continue;
      }
      drmModeRes* res = drmModeGetResources(fd);
      if (!res) {
        tried += card + ": not a KMS device; ";
        close(fd);
        continue;
      }
      std::vector<KmsConnector> conns = list_connectors(fd, res);
      try {
        int ci = select_connector(conns, o.kms_connector);
        int mi = select_mode(conns[size_t(ci)].modes, parse_kms_mode(o.kms_mode));
        fd_ = fd;
        card_ = card;
        setup(res, conns[size_t(ci)], conns[size_t(ci)].modes[size_t(mi)]);
        drmModeFreeResources(res);
        lock_console();
        return;
      } catch (const InputError& e) {
        tried += card + ": " + e.what() + "; ";
        drmModeFreeResources(res);
        close(fd);
        fd_ = -1;
        if (!o.kms_card.empty() || !o.kms_connector.empty()) throw;
      }
    }
    // Asking for KMS where there is no output is a bad setting (exit 2, as other bad input), not a crash.
    throw InputError("kms display: no usable output (" + (tried.empty() ? std::string("no /dev/dri/card*") : tried) + ")");
  }

  ~KmsDisplay() override {
    if (saved_crtc_) {  // give the console back its mode
      drmModeSetCrtc(fd_, saved_crtc_->crtc_id, saved_crtc_->buffer_id, saved_crtc_->x, saved_crtc_->y, &connector_id_, 1,
                     &saved_crtc_->mode);
      drmModeFreeCrtc(saved_crtc_);
    }
    if (ctx_.display != EGL_NO_DISPLAY) {
      eglMakeCurrent(ctx_.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (surface_ != EGL_NO_SURFACE) eglDestroySurface(ctx_.display, surface_);
      eglDestroyContext(ctx_.display, ctx_.context);
      eglTerminate(ctx_.display);
    }
    if (bo_) gbm_surface_release_buffer(gbm_surface_, bo_);
    if (gbm_surface_) gbm_surface_destroy(gbm_surface_);
    if (gbm_) gbm_device_destroy(gbm_);
    if (fd_ >= 0) close(fd_);
  }

  DisplayKind kind() const override { return DisplayKind::Kms; }
  int width() const override { return mode_.hdisplay; }
  int height() const override { return mode_.vdisplay; }

  void present() override {
    if (!eglSwapBuffers(ctx_.display, surface_)) throw_egl("eglSwapBuffers (kms)");
    gbm_bo* next = gbm_surface_lock_front_buffer(gbm_surface_);
    if (!next) throw std::runtime_error("kms display: no front buffer after swap");
    uint32_t fb = fb_for(next);
    ++stats_.presents;
    if (!mode_set_) {
      if (drmModeSetCrtc(fd_, crtc_id_, fb, 0, 0, &connector_id_, 1, &mode_) != 0)
        throw std::runtime_error(std::string("kms display: drmModeSetCrtc failed: ") + std::strerror(errno) +
                                 " (is another program, e.g. a desktop, the DRM master?)");
      mode_set_ = true;
      ++stats_.modesets;
    } else {
      flip_pending_ = true;
      if (drmModePageFlip(fd_, crtc_id_, fb, DRM_MODE_PAGE_FLIP_EVENT, this) != 0)
        throw std::runtime_error(std::string("kms display: page flip failed: ") + std::strerror(errno));
      ++stats_.flips_queued;
      while (flip_pending_) wait_flip(-1);  // the flip completes at vblank
    }
    if (bo_) gbm_surface_release_buffer(gbm_surface_, bo_);
    bo_ = next;
  }
  std::vector<UiEvent> poll_events() override { return {}; }
  void wait_events(double timeout_s) override {
    pollfd p{fd_, POLLIN, 0};
    poll(&p, 1, int(timeout_s * 1000.0));
  }
  DisplayStats stats() const override { return stats_; }
  std::string describe() const override {
    return "kms " + card_ + " " + connector_name_ + " " + std::to_string(mode_.hdisplay) + "x" +
           std::to_string(mode_.vdisplay) + "@" + std::to_string(refresh_of(mode_)).substr(0, 5) + "Hz; " +
           describe_egl_gl(ctx_.display) + "; console: " + console_status_;
  }

 private:
  void setup(drmModeRes* res, const KmsConnector& conn, const KmsMode& mode) {
    drmModeConnector* c = drmModeGetConnector(fd_, conn.id);
    if (!c) throw std::runtime_error("kms display: connector vanished");
    mode_ = c->modes[mode.index];
    connector_id_ = c->connector_id;
    connector_name_ = conn.name;
    // A CRTC the connector's encoders can drive; the current one first.
    crtc_id_ = 0;
    drmModeEncoder* enc = c->encoder_id ? drmModeGetEncoder(fd_, c->encoder_id) : nullptr;
    if (enc && enc->crtc_id) crtc_id_ = enc->crtc_id;
    if (enc) drmModeFreeEncoder(enc);
    for (int e = 0; !crtc_id_ && e < c->count_encoders; ++e) {
      drmModeEncoder* en = drmModeGetEncoder(fd_, c->encoders[e]);
      if (!en) continue;
      for (int k = 0; k < res->count_crtcs; ++k)
        if (en->possible_crtcs & (1u << k)) {
          crtc_id_ = res->crtcs[k];
          break;
        }
      drmModeFreeEncoder(en);
    }
    drmModeFreeConnector(c);
    if (!crtc_id_) throw InputError("connector " + conn.name + ": no CRTC can drive it");
    saved_crtc_ = drmModeGetCrtc(fd_, crtc_id_);

    gbm_ = gbm_create_device(fd_);
    if (!gbm_) throw std::runtime_error("kms display: gbm_create_device failed");
    gbm_surface_ = gbm_surface_create(gbm_, mode_.hdisplay, mode_.vdisplay, GBM_FORMAT_XRGB8888,
                                      GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
    if (!gbm_surface_) throw std::runtime_error("kms display: gbm_surface_create failed");
    auto get_platform = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    EGLDisplay d = get_platform ? get_platform(EGL_PLATFORM_GBM_KHR, gbm_, nullptr) : eglGetDisplay((EGLNativeDisplayType)gbm_);
    EGLint major, minor;
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) throw_egl("kms display: EGL on GBM");
    ctx_ = create_gles3_context(d, EGL_WINDOW_BIT, GBM_FORMAT_XRGB8888);
    surface_ = eglCreateWindowSurface(d, ctx_.config, (EGLNativeWindowType)gbm_surface_, nullptr);
    if (surface_ == EGL_NO_SURFACE) throw_egl("kms display: eglCreateWindowSurface");
    if (!eglMakeCurrent(d, surface_, surface_, ctx_.context)) throw_egl("kms display: eglMakeCurrent");
    eglSwapInterval(d, 1);
  }

  uint32_t fb_for(gbm_bo* bo) {
    if (auto* fb = static_cast<Framebuffer*>(gbm_bo_get_user_data(bo))) return fb->id;
    auto* fb = new Framebuffer;
    uint32_t handles[4] = {gbm_bo_get_handle(bo).u32}, strides[4] = {gbm_bo_get_stride(bo)}, offsets[4] = {0};
    if (drmModeAddFB2(fd_, gbm_bo_get_width(bo), gbm_bo_get_height(bo), GBM_FORMAT_XRGB8888, handles, strides, offsets,
                      &fb->id, 0) != 0) {
      delete fb;
      throw std::runtime_error(std::string("kms display: drmModeAddFB2 failed: ") + std::strerror(errno));
    }
    gbm_bo_set_user_data(bo, fb, destroy_fb);
    return fb->id;
  }

  void wait_flip(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return;
    drmEventContext ev{};
    ev.version = 2;
    ev.page_flip_handler = [](int, unsigned, unsigned, unsigned, void* data) {
      auto* self = static_cast<KmsDisplay*>(data);
      self->flip_pending_ = false;
      ++self->stats_.flips_completed;
    };
    drmHandleEvent(fd_, &ev);
  }

  void lock_console() {
    std::string why;
    std::unique_ptr<VtOps> vt = open_process_vt(why);
    console_ = std::make_unique<ConsoleLock>(std::move(vt));
    console_status_ = console_->status().empty() ? why : console_->status();
  }

  std::unique_ptr<ConsoleLock> console_;  // released last of all (declared first): the console comes back after the CRTC
  std::string console_status_;
  int fd_ = -1;
  std::string card_, connector_name_;
  drmModeModeInfo mode_{};
  uint32_t connector_id_ = 0, crtc_id_ = 0;
  drmModeCrtc* saved_crtc_ = nullptr;
  gbm_device* gbm_ = nullptr;
  gbm_surface* gbm_surface_ = nullptr;
  gbm_bo* bo_ = nullptr;
  EglContext ctx_;
  EGLSurface surface_ = EGL_NO_SURFACE;
  bool mode_set_ = false, flip_pending_ = false;
  DisplayStats stats_;
};

}  // namespace

std::unique_ptr<Display> open_kms_display(const DisplayOptions& o) { return std::make_unique<KmsDisplay>(o); }

bool kms_usable(const DisplayOptions& o, std::string* why) {
  std::string tried;
  for (const std::string& card : candidate_cards(o)) {
    int fd = open(card.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
      tried += card + ": " + std::strerror(errno) + "; ";
      continue;
    }
    drmModeRes* res = drmModeGetResources(fd);
    bool ok = false;
    if (res) {
      std::vector<KmsConnector> conns = list_connectors(fd, res);
      try {
        select_connector(conns, o.kms_connector);
        ok = true;
      } catch (const InputError& e) {
        tried += card + ": " + e.what() + "; ";
      }
      drmModeFreeResources(res);
    } else {
      tried += card + ": no KMS resources; ";
    }
    close(fd);
    if (ok) return true;
  }
  if (why) *why = tried.empty() ? "no /dev/dri/card*" : tried;
  return false;
}

}  // namespace fdvr
