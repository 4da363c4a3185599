#include "study_layout.h"

#include <algorithm>
#include <cmath>

namespace fdvr {

float study_em(int w, int h) { return std::clamp(std::min(h / 24.f, w / 36.f), 12.f, 56.f); }

StudyLayout study_layout(int w, int h, double aspect) {
  StudyLayout l;
  const float W = float(std::max(w, 1)), H = float(std::max(h, 1));
  // The bands take at most half the height (tiny windows: smaller type rather than no image).
  l.em = std::min(study_em(w, h), 0.5f * H / 7.3f);
  const float em = l.em;
  // Top: two lines of the question at 0.9 em. Bottom: a button row (2.2 em), the clock bar and a line of key
  // help, with margins.
  const float top_h = em * 2.7f, button_h = em * 2.2f, bottom_h = em * 4.6f;
  l.top = {0, 0, W, std::min(top_h, H)};
  l.bottom = {0, std::max(l.top.y1, H - bottom_h), W, H};
  // The largest rectangle of the stated aspect between the bands, centred in that space.
  const float avail_w = W, avail_h = std::max(1.f, l.bottom.y0 - l.top.y1);
  const float a = float(aspect > 0 ? aspect : 1.0);
  float iw = avail_w, ih = avail_w / a;
  if (ih > avail_h) ih = avail_h, iw = avail_h * a;
  iw = std::max(1.f, std::floor(iw));
  ih = std::max(1.f, std::floor(ih));
  l.image.x0 = std::floor(0.5f * (W - iw));
  l.image.y0 = std::floor(l.top.y1 + 0.5f * (avail_h - ih));
  l.image.x1 = l.image.x0 + iw;
  l.image.y1 = l.image.y0 + ih;
  // Three equal slots centred in the button row.
  const float gap = em * 0.6f;
  const float bw = std::min(em * 8.f, (W - gap * 4.f) / 3.f);
  const float y0 = l.bottom.y0 + em * 0.4f, y1 = y0 + button_h;
  const float cx = 0.5f * W;
  const float xs[3] = {cx - 1.5f * bw - gap, cx - 0.5f * bw, cx + 0.5f * bw + gap};
  for (int i = 0; i < 3; ++i) l.slots[i] = {xs[i], y0, xs[i] + bw, y1};
  l.clock_y = y1 + em * 0.35f;
  l.footer_y = l.clock_y + em * 0.55f;
  return l;
}

StudyButton slot_button(const StudyLayout& l, ButtonSlot slot, std::string id, std::string label) {
  const PixelRect& r = l.slots[int(slot)];
  return {std::move(id), std::move(label), r.x0, r.y0, r.x1, r.y1};
}

}  // namespace fdvr
