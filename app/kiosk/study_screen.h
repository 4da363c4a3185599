// What the study mode puts over (or instead of) the rendered image, as plain data, and its drawing with
// Dear ImGui's draw lists (no ImGui windows: no first-frame layout pass, the same pixels every frame).
// The study mode builds a StudyScreen for the framebuffer size; its buttons are also what taps and clicks
// are tested against, so what is drawn is what is hit.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "study_layout.h"

namespace fdvr {

struct StudyScreen {
  StudyLayout layout;       // where the image, the bands and the buttons are (study_layout.h)
  bool hide_image = true;   // question, rest, reader ID and end screens: nothing of the case is seen
  bool bands = true;        // paint the bands around the image (the author's screen does not: its HUD is there)
  std::string title;        // top line ("Case 3 of 35")
  std::string body;         // centred, wrapped (the question on the hidden-image screens)
  std::string banner;       // the question band above the image (the primary or secondary question)
  std::string footer;       // small line at the bottom (key help)
  std::string readout;      // interactive trials: the lens values, above the key help
  std::vector<StudyButton> buttons;
  std::optional<std::array<float, 2>> crosshair;  // pixels
  std::optional<std::array<float, 4>> arrow;      // from x, y, to x, y (pixels)
  std::optional<std::array<float, 3>> circle;     // centre x, y, radius (pixels)
  double time_left_fraction = -1;                 // a bar while the clock runs; < 0: none
  std::string status;       // author mode: the second question and the case's state, in the button row

  // Author mode: the question editor (question_editor.h), drawn over the image.
  struct Editor {
    std::string title;        // which case
    std::array<std::string, 2> labels, texts;
    int field = 0;            // the field with the cursor
    size_t cursor = 0;        // byte offset in texts[field]
    std::string hint;         // its keys
    std::string message;      // why a confirmation was refused
  };
  std::optional<Editor> editor;
};

// Where the question editor's field `i` (0, 1) is drawn: clicks there choose the field.
PixelRect question_field_rect(const StudyLayout& layout, int i);

// Draws into the bound framebuffer (w x h), after the image; the kiosk's HUD context (hud.h) must exist.
void draw_study_screen(const StudyScreen& screen, int w, int h);

}  // namespace fdvr
