#include "study_screen.h"

#include <GLES3/gl3.h>
#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>

namespace fdvr {

namespace {

void centred_text(ImDrawList* dl, float size, float cx, float y, float wrap, ImU32 col, const std::string& s) {
  ImFont* font = ImGui::GetFont();
  // Wrapped lines are centred one by one (ImGui wraps but aligns left).
  size_t start = 0;
  while (start <= s.size()) {
    size_t nl = s.find('\n', start);
    std::string para = s.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
    const char* p = para.c_str();
    const char* end = p + para.size();
    if (p == end) y += size;
    while (p < end) {
      const char* brk = font->CalcWordWrapPositionA(size / font->FontSize, p, end, wrap);
      if (brk == p) brk = p + 1;
      ImVec2 sz = font->CalcTextSizeA(size, 1e9f, 0.f, p, brk);
      dl->AddText(font, size, ImVec2(cx - 0.5f * sz.x, y), col, p, brk);
      y += size * 1.15f;
      p = brk;
      while (p < end && *p == ' ') ++p;
    }
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
}

// The editor panel's geometry, in em from the top band (the fields and their labels).
constexpr float kPanelTop = 0.4f, kFirstLabel = 1.7f, kFieldStep = 5.0f, kLabelToBox = 0.8f, kBoxH = 3.4f;

void draw_editor(ImDrawList* dl, const StudyLayout& L, const StudyScreen::Editor& e, float W) {
  const float em = L.em;
  ImFont* font = ImGui::GetFont();
  const float y0 = L.top.y1 + kPanelTop * em, y1 = y0 + (kFirstLabel + 2 * kFieldStep + 2.4f) * em;
  // Opaque: the HUD is under it.
  dl->AddRectFilled(ImVec2(0.5f * em, y0), ImVec2(W - 0.5f * em, y1), IM_COL32(24, 28, 38, 255), em * 0.3f);
  dl->AddRect(ImVec2(0.5f * em, y0), ImVec2(W - 0.5f * em, y1), IM_COL32(150, 190, 255, 255), em * 0.3f, 0, 2.f);
  centred_text(dl, em * 0.75f, 0.5f * W, y0 + 0.45f * em, W - 2 * em, IM_COL32(245, 245, 245, 255), e.title);
  for (int i = 0; i < 2; ++i) {
    const PixelRect r = question_field_rect(L, i);
    const bool active = i == e.field;
    dl->AddText(font, em * 0.6f, ImVec2(r.x0, r.y0 - kLabelToBox * em), IM_COL32(180, 180, 190, 255),
                e.labels[size_t(i)].c_str());
    dl->AddRectFilled(ImVec2(r.x0, r.y0), ImVec2(r.x1, r.y1), IM_COL32(8, 10, 14, 255), em * 0.15f);
    const ImU32 edge = active ? IM_COL32(255, 220, 40, 255) : IM_COL32(90, 100, 120, 255);
    dl->AddRect(ImVec2(r.x0, r.y0), ImVec2(r.x1, r.y1), edge, em * 0.15f, 0, active ? 3.f : 1.f);
    // The cursor is a bar in the text itself, so it wraps with it.
    std::string t = e.texts[size_t(i)];
    if (active) t.insert(std::min(e.cursor, t.size()), "|");
    dl->AddText(font, em * 0.8f, ImVec2(r.x0 + 0.3f * em, r.y0 + 0.25f * em), IM_COL32(245, 245, 245, 255), t.c_str(),
                nullptr, r.width() - 0.6f * em);
  }
  const float yb = question_field_rect(L, 1).y1 + 0.35f * em;
  if (!e.message.empty())
    centred_text(dl, em * 0.65f, 0.5f * W, yb, W - 2 * em, IM_COL32(255, 120, 100, 255), e.message);
  centred_text(dl, em * 0.55f, 0.5f * W, yb + 0.9f * em, W - 2 * em, IM_COL32(180, 180, 190, 255), e.hint);
}

}  // namespace

PixelRect question_field_rect(const StudyLayout& L, int i) {
  const float em = L.em;
  const float y = L.top.y1 + (kPanelTop + kFirstLabel + float(i) * kFieldStep + kLabelToBox) * em;
  return {1.5f * em, y, L.top.x1 - 1.5f * em, y + kBoxH * em};
}

void draw_study_screen(const StudyScreen& s, int w, int h) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(w), float(h));
  io.DeltaTime = 1.f / 60.f;
  io.FontGlobalScale = 1.f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const StudyLayout& L = s.layout;
  const float em = L.em, W = float(w), H = float(h);
  const ImU32 white = IM_COL32(245, 245, 245, 255), dim = IM_COL32(180, 180, 190, 255);

  if (s.hide_image) {
    dl->AddRectFilled(ImVec2(0, 0), ImVec2(W, H), IM_COL32(18, 20, 26, 255));
  } else if (s.bands) {
    // The bands around the image are solid, so their text is legible whatever the image shows; the image
    // itself is covered by nothing but the study's marks (arrow, crosshair, circle).
    const ImU32 band = IM_COL32(18, 20, 26, 255);
    dl->AddRectFilled(ImVec2(0, 0), ImVec2(W, L.image.y0), band);
    dl->AddRectFilled(ImVec2(0, L.image.y1), ImVec2(W, H), band);
    dl->AddRectFilled(ImVec2(0, L.image.y0), ImVec2(L.image.x0, L.image.y1), band);
    dl->AddRectFilled(ImVec2(L.image.x1, L.image.y0), ImVec2(W, L.image.y1), band);
  }
  if (s.arrow) {
    const auto& a = *s.arrow;
    const ImVec2 from(a[0], a[1]), to(a[2], a[3]);
    const float dx = to.x - from.x, dy = to.y - from.y, len = std::max(1.f, std::hypot(dx, dy));
    const float ux = dx / len, uy = dy / len, head = em * 0.8f;
    const ImU32 col = IM_COL32(255, 220, 40, 255);
    dl->AddLine(from, ImVec2(to.x - ux * head * 0.8f, to.y - uy * head * 0.8f), col, em * 0.18f);
    dl->AddTriangleFilled(to, ImVec2(to.x - ux * head - uy * head * 0.5f, to.y - uy * head + ux * head * 0.5f),
                          ImVec2(to.x - ux * head + uy * head * 0.5f, to.y - uy * head - ux * head * 0.5f), col);
  }
  if (s.circle) {
    const auto& c = *s.circle;
    dl->AddCircle(ImVec2(c[0], c[1]), std::max(2.f, c[2]), IM_COL32(80, 230, 120, 255), 64, 2.f);
  }
  if (s.crosshair) {
    const float x = (*s.crosshair)[0], y = (*s.crosshair)[1], r = em * 0.9f, gap = em * 0.2f;
    for (int pass = 0; pass < 2; ++pass) {  // dark outline under a bright line: visible on any image
      const ImU32 col = pass ? IM_COL32(60, 255, 255, 255) : IM_COL32(0, 0, 0, 200);
      const float t = pass ? 2.f : 4.f;
      dl->AddLine(ImVec2(x - r, y), ImVec2(x - gap, y), col, t);
      dl->AddLine(ImVec2(x + gap, y), ImVec2(x + r, y), col, t);
      dl->AddLine(ImVec2(x, y - r), ImVec2(x, y - gap), col, t);
      dl->AddLine(ImVec2(x, y + gap), ImVec2(x, y + r), col, t);
    }
  }
  if (!s.banner.empty()) centred_text(dl, em * 0.9f, 0.5f * W, L.top.y0 + em * 0.3f, W - em, white, s.banner);
  if (!s.title.empty() && s.banner.empty()) centred_text(dl, em * 0.8f, 0.5f * W, em * 0.5f, W - em, dim, s.title);
  if (!s.body.empty()) centred_text(dl, em, 0.5f * W, H * 0.28f, std::min(W - 2 * em, em * 28.f), white, s.body);
  if (s.time_left_fraction >= 0) {
    const float y = L.clock_y, x0 = em, x1 = W - em;  // between the buttons and the key help
    dl->AddRectFilled(ImVec2(x0, y), ImVec2(x1, y + em * 0.3f), IM_COL32(60, 60, 60, 200));
    dl->AddRectFilled(ImVec2(x0, y), ImVec2(x0 + float(std::clamp(s.time_left_fraction, 0.0, 1.0)) * (x1 - x0), y + em * 0.3f),
                      IM_COL32(90, 160, 255, 230));
  }
  for (const StudyButton& b : s.buttons) {
    dl->AddRectFilled(ImVec2(b.x0, b.y0), ImVec2(b.x1, b.y1), IM_COL32(40, 70, 120, 235), em * 0.3f);
    dl->AddRect(ImVec2(b.x0, b.y0), ImVec2(b.x1, b.y1), IM_COL32(150, 190, 255, 255), em * 0.3f, 0, 2.f);
    centred_text(dl, em, 0.5f * (b.x0 + b.x1), 0.5f * (b.y0 + b.y1) - 0.55f * em, b.x1 - b.x0, white, b.label);
  }
  if (!s.status.empty()) centred_text(dl, em * 0.6f, 0.5f * W, L.slots[0].y0, W - em, dim, s.status);
  if (s.editor) draw_editor(dl, L, *s.editor, W);
  if (!s.footer.empty()) centred_text(dl, em * 0.55f, 0.5f * W, L.footer_y, W - em, dim, s.footer);
  if (!s.readout.empty()) {  // in the middle slot, which has no button while the image is shown
    const PixelRect& c = L.slots[int(ButtonSlot::Centre)];
    centred_text(dl, em * 0.5f, 0.5f * (c.x0 + c.x1), c.y0 + em * 0.1f, c.width(), IM_COL32(255, 220, 120, 255), s.readout);
  }
  ImGui::Render();
  glViewport(0, 0, w, h);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace fdvr
