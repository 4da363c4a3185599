// The study author's on-screen editor of a case's questions: two one-line text fields (the question asked
// with the image hidden and over the image, and the one after "yes"), edited with the keyboard, without a
// display (study_mode.* feeds it keys and typed characters and draws what it holds).
//
// Keys: typed characters insert at the cursor; Left/Right, Home/End move it; Backspace/Delete remove a
// character; Tab, Shift+Tab, Up, Down switch fields; Enter confirms, Escape cancels (the caller decides
// what a confirmation saves). Text is UTF-8; the cursor is a byte offset on a character boundary.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace fdvr {

class QuestionEditor {
 public:
  enum class Outcome { Editing, Confirm, Cancel };

  void open(const std::string& case_id, const std::string& primary, const std::string& secondary);
  void close() { open_ = false; }
  bool is_open() const { return open_; }
  const std::string& case_id() const { return case_id_; }

  // A key press or repeat (keys:: codes, keys::Mod* bits). Printable keys do nothing here: their text comes
  // as on_text.
  Outcome on_key(int key, int mods);
  void on_text(char32_t c);

  int field() const { return field_; }
  void set_field(int f);
  const std::string& text(int f) const { return text_[size_t(f)]; }
  size_t cursor() const { return cursor_; }
  std::string message;  // why the last confirmation was refused (empty: none)

 private:
  bool open_ = false;
  std::string case_id_;
  std::array<std::string, 2> text_;
  int field_ = 0;
  size_t cursor_ = 0;
};

// UTF-8 helpers (the editor's and its tests').
std::string utf8_encode(char32_t c);
size_t utf8_length(const std::string& s);  // in characters

}  // namespace fdvr
