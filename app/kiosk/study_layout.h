// Where the study screens put things, as plain rectangles in framebuffer pixels (no drawing, no display):
// the case image at the study's `image_aspect` in a region that nothing else covers, a band above it for
// the question and a band below it for the buttons, the clock and the key help.
//
// The buttons sit in three fixed slots, and a slot never changes meaning: Yes is always left, No always
// right, the neutral "go on" buttons (Show image, Continue, Start) always in the middle. The thesis's
// secondary screen has a single No button; placed where Yes was, the second click of a double-click on Yes
// answered "no". With fixed slots the place a click lands on means the same thing on every screen, and the
// study mode also ignores pointer presses for kPointerGuardS after any screen change (study_mode.h).
#pragma once

#include <algorithm>
#include <string>

namespace fdvr {

struct PixelRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
  bool overlaps(const PixelRect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

struct StudyButton {
  std::string id;     // "show", "yes", "no", "next"
  std::string label;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // framebuffer pixels
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
  PixelRect rect() const { return {x0, y0, x1, y1}; }
};

enum class ButtonSlot { Left, Centre, Right };  // yes | show / continue / start | no

struct StudyLayout {
  float em = 16;      // the type size of the study screens
  PixelRect image;    // the case image, exactly image_aspect wide per high, centred between the bands
  PixelRect top;      // question band (full width, above the image)
  PixelRect bottom;   // buttons, clock bar and key help (full width, below the image)
  PixelRect slots[3]; // the button slots, inside `bottom`
  float clock_y = 0;  // the clock bar's top edge (inside `bottom`, below the buttons)
  float footer_y = 0; // the key help line's top edge
};

// The type size of the study screens: large, from the framebuffer's size.
float study_em(int w, int h);

StudyLayout study_layout(int w, int h, double image_aspect);

StudyButton slot_button(const StudyLayout& layout, ButtonSlot slot, std::string id, std::string label);

// A point of the image (u, v in 0..1, (0,0) top left) in framebuffer pixels, and back (any pixel: outside
// the image the result lies outside 0..1).
inline void image_to_pixel(const StudyLayout& l, double u, double v, float* x, float* y) {
  *x = l.image.x0 + float(u) * l.image.width();
  *y = l.image.y0 + float(v) * l.image.height();
}
inline void pixel_to_image(const StudyLayout& l, double x, double y, double* u, double* v) {
  *u = (x - l.image.x0) / std::max(1.f, l.image.width());
  *v = (y - l.image.y0) / std::max(1.f, l.image.height());
}

}  // namespace fdvr
