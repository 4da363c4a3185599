#include "hud.h"

#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>
#include <GLES3/gl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace fdvr {

namespace {

const char* kFallbackFonts[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                "/usr/share/fonts/TTF/DejaVuSans.ttf"};

bool readable(const std::string& p) { return std::ifstream(p).good(); }

// The depth gauge: the volume's depth range as a bar, the in-focus band over it, the focus as a line.
void depth_gauge(const HudModel& m, float width, float height) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const double lo = m.depth_near_mm, hi = std::max(m.depth_far_mm, lo + 1e-3);
  // Show a little beyond the volume so a focus outside it is still visible at the ends.
  const double pad = 0.15 * (hi - lo), a = lo - pad, b = hi + pad;
  auto x_of = [&](double d) { return p.x + float(std::clamp((d - a) / (b - a), 0.0, 1.0)) * width; };
  dl->AddRectFilled(p, ImVec2(p.x + width, p.y + height), IM_COL32(40, 40, 40, 220));
  dl->AddRectFilled(ImVec2(x_of(lo), p.y + height * 0.25f), ImVec2(x_of(hi), p.y + height * 0.75f), IM_COL32(110, 110, 120, 255));
  const float b0 = x_of(m.focus_mm - m.half_range_mm), b1 = x_of(m.focus_mm + m.half_range_mm);
  dl->AddRectFilled(ImVec2(b0, p.y), ImVec2(std::max(b1, b0 + 2.f), p.y + height), IM_COL32(80, 200, 120, 150));
  const float fx = x_of(m.focus_mm);
  dl->AddLine(ImVec2(fx, p.y - 2), ImVec2(fx, p.y + height + 2), IM_COL32(255, 230, 60, 255), 3.f);
  ImGui::Dummy(ImVec2(width, height));
  ImGui::Text("depth %.0f..%.0f mm", lo, hi);
}

// Which colour means near (in focus) and which far (blurred) for each FBCC mode (thesis 4.1.2).
const char* fbcc_legend(const std::string& mode) {
  if (mode == "gradient-red-blue") return "red = in focus ... blue = most blurred";
  if (mode == "discrete-red-blue") return "red = in focus, blue = blurred";
  if (mode == "discrete-yellow-cyan") return "yellow = in focus, cyan = blurred";
  return "natural colours";
}

// Rows of "label  text", the labels in one colour and the texts aligned after the widest label; inactive rows
// greyed. (Plain text, not ImGui tables: stretch and fit-to-content tables collapse inside an auto-resizing
// window.)
void label_rows(const std::vector<HudHelpRow>& rows, const ImVec4& label_colour) {
  float label_w = 0;
  for (const HudHelpRow& r : rows) label_w = std::max(label_w, ImGui::CalcTextSize(r.input.c_str()).x);
  const float x0 = ImGui::GetCursorPosX(), gap = ImGui::GetFontSize() * 0.8f;
  const ImVec4 grey(0.55f, 0.55f, 0.58f, 1);
  for (const HudHelpRow& r : rows) {
    ImGui::TextColored(r.active ? label_colour : grey, "%s", r.input.c_str());
    ImGui::SameLine(0, 0);
    ImGui::SetCursorPosX(x0 + label_w + gap);  // window coordinates (SameLine's offset is from the group's left)
    ImGui::TextColored(r.active ? ImVec4(1, 1, 1, 1) : grey, "%s", r.what.c_str());
  }
}

// Every key of the kiosk (keyboard_mouse.h), grouped as a newcomer looks for them, and beside them what each
// connected device's bound inputs do (its bindings file, in words: binding_help.h).
// `scale` is the panel's type scale: each layout shrinks it until the panel fits the screen (a 3D mouse alone
// binds 14 inputs), and lets it grow back to 1 when it fits with room to spare.
void help_panel(const HudModel& m, int w, int h, float margin, ImGuiWindowFlags flags, float& scale) {
  static const std::vector<HudHelpRow> keys = {
      {"P / middle click", "focus on what is at the centre / under the pointer (start here)"},
      {"F / V", "focus 5 mm farther / nearer"},
      {"A / Z", "aperture 8 mm wider / narrower (shift: 1 mm): more / less depth blur"},
      {"R / E", "in-focus band 2 mm wider / narrower"},
      {"[ / ]", "select the previous / next material"},
      {"B / N, shift+B", "selected material: less / more blur (TFBB)"},
      {"C", "next focus colour coding (FBCC)"},
      {"X / shift+X", "FBCC strength down / up"},
      {"G", "next edge colour"},
      {"S / L", "focus sweep on/off / focus lock on/off"},
      {"I / K, U / J", "tilt the plane of focus 2 degrees (top / right farther or nearer)"},
      {"O", "focus along: first point, then the plane through a second"},
      {"W", "rocking on/off (motion parallax about the focus point)"},
      {"arrows, left drag", "orbit"},
      {"shift+arrows, right drag", "pan"},
      {"PgUp/PgDn, +/-, wheel", "zoom (the focus stays on its point)"},
      {"Q / shift+Q", "roll"},
      {"T", "next colour preset"},
      {"F12 / Enter", "snapshot of the image (no HUD)"},
      {"Backspace", "back to the start view"},
      {"H", "hide / show the HUD"},
      {"F1 / ?", "this help"},
      {"Esc", "quit"},
  };
  ImGui::SetNextWindowBgAlpha(0.96f);
  ImGui::SetNextWindowPos(ImVec2(float(w) * 0.5f, float(h) * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::Begin("help", nullptr, flags);
  ImGui::SetWindowFontScale(scale);
  // The content's extent, measured from the groups (the window itself never grows past the screen).
  ImVec2 extent(0, 0);
  auto measure = [&] {
    const ImVec2 r = ImGui::GetItemRectMax();
    extent = ImVec2(std::max(extent.x, r.x), std::max(extent.y, r.y));
  };
  ImGui::BeginGroup();
  ImGui::TextUnformatted("Keys");
  ImGui::Separator();
  label_rows(keys, ImVec4(1, 0.9f, 0.3f, 1));
  ImGui::EndGroup();
  measure();
  // Devices to the right of the keys: one tall column would not fit a 1280x800 screen at kiosk type size.
  ImGui::SameLine(0, ImGui::GetFontSize() * 1.5f);
  ImGui::BeginGroup();
  for (const HudDeviceHelp& d : m.device_help) {
    ImGui::Text("%s (%s)", d.device.c_str(), d.state.c_str());
    ImGui::Separator();
    label_rows(d.rows, ImVec4(0.5f, 0.85f, 1, 1));
    ImGui::Spacing();
  }
  if (m.device_help.empty()) ImGui::TextUnformatted("No knob, 3D mouse or foot switch is connected.");
  if (!m.devices_absent.empty()) {
    std::string absent;
    for (const std::string& n : m.devices_absent) absent += "\n  " + n;
    ImGui::Text("Also bound, not connected:%s", absent.c_str());
  }
  ImGui::EndGroup();
  measure();
  const ImVec2 pad = ImGui::GetStyle().WindowPadding, pos = ImGui::GetWindowPos();
  const ImVec2 size(extent.x - pos.x + pad.x, extent.y - pos.y + pad.y);
  if (size.x > 0 && size.y > 0) {
    const float fit = std::min((float(w) - 2 * margin) / size.x, (float(h) - 2 * margin) / size.y);
    scale = std::clamp(scale * fit, 0.35f, 1.f);
  }
  ImGui::End();
}

// The lens panel (top left), the frame panel (top right), the patient line and the message (bottom), within the
// rows y0..y1 (the image's rows on the author's study screen; the whole window elsewhere).
void hud_panels(const HudModel& m, int w, float y0, float y1, float margin, ImGuiWindowFlags flags) {
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::SetNextWindowPos(ImVec2(margin, y0 + margin));
  ImGui::Begin("lens", nullptr, flags);
  ImGui::Text("Focus %.0f mm from the eye%s%s", m.focus_mm, m.focus_locked ? "  [LOCK]" : "", m.sweeping ? "  [SWEEP]" : "");
  ImGui::Text("Aperture %.1f mm (A/Z)", m.aperture_mm);
  ImGui::Text("In-focus band +/-%.1f mm", m.half_range_mm);
  if (m.tilt_x_deg != 0 || m.tilt_y_deg != 0) ImGui::Text("Tilt %.1f / %.1f deg", m.tilt_x_deg, m.tilt_y_deg);
  const float em = ImGui::GetFontSize();
  depth_gauge(m, em * 11.f, em * 0.9f);
  // The first thing a newcomer needs: a focus outside the volume blurs everything once the aperture opens.
  if (m.focus_mm < m.depth_near_mm || m.focus_mm > m.depth_far_mm)
    ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "Focus is outside the volume: press P");
  ImGui::Separator();
  ImGui::Text("Blur per material (B less, N more)");
  for (const HudMaterial& mat : m.materials)
    ImGui::TextColored(mat.selected ? ImVec4(1, 0.9f, 0.3f, 1) : ImVec4(0.9f, 0.9f, 0.9f, 1), "%s %-12s %d of %d%s",
                       mat.selected ? ">" : " ", mat.name.c_str(), mat.blur, std::max(m.n_max, mat.blur),
                       mat.blur <= 1 ? " (sharp)" : "");
  ImGui::Text("Colours: %s", m.preset.c_str());
  ImGui::Text("Focus colours (C): %s", m.fbcc_mode.c_str());
  if (m.fbcc_mode != "none") ImGui::Text("  %s, strength %.2f", fbcc_legend(m.fbcc_mode), m.fbcc_strength);
  ImGui::Text("Edges (G): %s", m.edge.c_str());
  ImGui::TextColored(ImVec4(0.7f, 0.7f, 0.75f, 1), "F1 or ?: all keys");
  ImGui::End();

  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::SetNextWindowPos(ImVec2(float(w) - margin, y0 + margin), ImGuiCond_Always, ImVec2(1.f, 0.f));
  ImGui::Begin("frame", nullptr, flags);
  ImGui::Text("frame %.1f ms", m.frame_ms);
  ImGui::Text("render %.1f ms", m.render_ms);
  ImGui::Text("image %dx%d (%.0f%% resolution)", m.image_w, m.image_h, 100.0 * m.scale);
  ImGui::Text("ray step x%.1f%s", m.step_factor, m.step_factor > 1 ? " (coarse while moving)" : "");
  ImGui::Text("%s", m.state.c_str());
  ImGui::Text("view yaw %.0f, pitch %.0f, roll %.0f deg", m.yaw, m.pitch, m.roll);
  ImGui::Text("zoom x%.2f", std::exp2(m.zoom));
  ImGui::Text("%s", m.backend.c_str());
  for (const HudDevice& d : m.devices) ImGui::Text("%s: %s", d.name.c_str(), d.state.c_str());
  ImGui::End();

  if (!m.patient.empty()) {  // bottom left, where a reader checks it before reading
    ImGui::SetNextWindowBgAlpha(0.6f);
    ImGui::SetNextWindowPos(ImVec2(margin, y1 - margin), ImGuiCond_Always, ImVec2(0.f, 1.f));
    ImGui::Begin("patient", nullptr, flags);
    ImGui::Text("%s", m.patient.c_str());
    ImGui::End();
  }

  if (!m.message.empty()) {
    ImGui::SetNextWindowBgAlpha(0.6f);
    ImGui::SetNextWindowPos(ImVec2(float(w) * 0.5f, y1 - margin), ImGuiCond_Always, ImVec2(0.5f, 1.f));
    ImGui::Begin("message", nullptr, flags);
    ImGui::Text("%s", m.message.c_str());
    ImGui::End();
  }
}

}  // namespace

Hud::Hud(double font_px, const std::string& font_file) : font_px_(font_px) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // a kiosk keeps no UI layout file
  std::string font = font_file;
  if (font.empty())
    for (const char* f : kFallbackFonts)
      if (readable(f)) {
        font = f;
        break;
      }
  if (!font.empty() && readable(font)) {
    // Beyond ImGui's default Latin-1: the letters of most European languages, Greek, typographic punctuation
    // and the comparison signs, so a study author's questions ("Stenose >= 50 %?" with its own signs) show.
    static const ImWchar kRanges[] = {0x0020, 0x00FF, 0x0100, 0x017F, 0x0370, 0x03FF, 0x2010, 0x205E,
                                      0x2190, 0x2199, 0x2200, 0x22FF, 0};
    io.Fonts->AddFontFromFileTTF(font.c_str(), float(font_px), nullptr, kRanges);
  } else {
    ImFontConfig cfg;
    cfg.SizePixels = float(font_px);  // the built-in bitmap font, scaled
    io.Fonts->AddFontDefault(&cfg);
  }
  ImGui::StyleColorsDark();
  ImGuiStyle& st = ImGui::GetStyle();
  st.WindowRounding = 6.f;
  st.WindowPadding = ImVec2(float(font_px) * 0.5f, float(font_px) * 0.4f);
  ImGui_ImplOpenGL3_Init("#version 300 es");
}

Hud::~Hud() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext();
}

void Hud::draw(const HudModel& m, int w, int h, double dt_s, int top, int bottom) {
  const float y0 = float(top), y1 = float(bottom < 0 ? h : bottom);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(w), float(h));
  io.DeltaTime = float(std::max(dt_s, 1e-4));
  // Large type, but never so large that the panels cannot fit a small window.
  io.FontGlobalScale = float(std::min(1.0, std::min(h / 22.0, w / 30.0) / font_px_));
  ImGui_ImplOpenGL3_NewFrame();
  // Auto-sized ImGui windows take the size measured in the frame before: lay every frame out twice, so a
  // panel fits its text now (a still view keeps the last frame on screen: "converged 32, idl" was clipped)
  // and even a one-frame screenshot shows the HUD.
  // The help panel takes a few more layouts to find its type scale (help_panel).
  for (int pass = 0, passes = m.help ? 5 : 2; pass < passes; ++pass) {
  ImGui::NewFrame();
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                                 ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoInputs;
  const float margin = float(font_px_) * 0.5f;
  if (m.panels) hud_panels(m, w, y0, y1, margin, flags);
  if (m.help) help_panel(m, w, h, margin, flags, help_scale_);
  if (pass + 1 < passes) ImGui::EndFrame();
  }
  first_ = false;
  ImGui::Render();
  glViewport(0, 0, w, h);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace fdvr
