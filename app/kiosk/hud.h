// The heads-up display: Dear ImGui drawn over the presented image through its OpenGL ES 3 backend. Read-only
// (the controls change values; the HUD shows them): lens values with units, the depth gauge, TFBB
// materials and their blur, FBCC, devices, frame timing. Large type; hidden with hud.toggle. It is drawn
// after the image is presented into the framebuffer and never enters the rendered image, so snapshots and
// saved frames never contain it (only a framebuffer screenshot asked for with --screenshot does).
#pragma once

#include <string>
#include <vector>

namespace fdvr {

struct HudMaterial {
  std::string name;
  int blur = 1;
  bool selected = false;
};

struct HudDevice {
  std::string name, state;
};

// The help overlay's part for one device: what each of its bound inputs does (binding_help.h).
struct HudHelpRow {
  std::string input, what;
  bool active = true;  // false: bound in another layer of the device (greyed)
};
struct HudDeviceHelp {
  std::string device, state;
  std::vector<HudHelpRow> rows;
};

struct HudModel {
  double focus_mm = 0, aperture_mm = 0, half_range_mm = 0;
  double tilt_x_deg = 0, tilt_y_deg = 0;  // tilted plane of focus; shown when either is non-zero
  double depth_near_mm = 0, depth_far_mm = 1;  // the volume's depth range in the current view
  bool focus_locked = false, sweeping = false;
  double yaw = 0, pitch = 0, roll = 0, zoom = 0;
  std::vector<HudMaterial> materials;
  std::string fbcc_mode, edge, preset;
  double fbcc_strength = 1;
  std::vector<HudDevice> devices;
  std::string backend;       // "cpu" / "cuda: device"
  std::string state;         // moving / refining n/N / converged (idle) / demo
  double frame_ms = 0, render_ms = 0, scale = 1, step_factor = 1;
  int accumulated = 0, refine_frames = 0;
  int image_w = 0, image_h = 0;
  std::string message;       // last snapshot or pick result, shown for a few seconds
  std::string patient;       // privacy.show_patient: "name, ID, study date"; empty: nothing shown
  bool help = false;         // the help overlay (F1 or ?, or a device's help.toggle)
  bool panels = true;        // the HUD's panels (false: H hid them, only the help overlay is drawn)
  std::vector<HudDeviceHelp> device_help;   // help overlay: each connected device's bound controls
  std::vector<std::string> devices_absent;  // help overlay: bound devices that are not connected
  int n_max = 0;             // the lens's largest blur level (TFBB n), for the legend
};

class Hud {
 public:
  Hud(double font_px, const std::string& font_file);
  ~Hud();
  Hud(const Hud&) = delete;
  Hud& operator=(const Hud&) = delete;
  // Draws into the bound framebuffer of size w x h.
  // The panels sit in the corners of the rows [top, bottom) of the w x h framebuffer (bottom < 0: h), so a
  // mode's bands above and below its image (the study's question and buttons) stay clear.
  void draw(const HudModel& model, int w, int h, double dt_s, int top = 0, int bottom = -1);

 private:
  double font_px_;
  bool first_ = true;
  float help_scale_ = 1.f;  // the help panel's type scale that fits the screen (hud.cpp: help_panel)
};

}  // namespace fdvr
