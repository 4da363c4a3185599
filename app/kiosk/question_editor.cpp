#include "question_editor.h"

#include "platform/display/display.h"

namespace fdvr {

namespace {

bool continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

}  // namespace

std::string utf8_encode(char32_t c) {
  std::string s;
  if (c < 0x80) {
    s += char(c);
  } else if (c < 0x800) {
    s += char(0xC0 | (c >> 6));
    s += char(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    s += char(0xE0 | (c >> 12));
    s += char(0x80 | ((c >> 6) & 0x3F));
    s += char(0x80 | (c & 0x3F));
  } else {
    s += char(0xF0 | (c >> 18));
    s += char(0x80 | ((c >> 12) & 0x3F));
    s += char(0x80 | ((c >> 6) & 0x3F));
    s += char(0x80 | (c & 0x3F));
  }
  return s;
}

size_t utf8_length(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += continuation(c) ? 0 : 1;
  return n;
}

void QuestionEditor::open(const std::string& case_id, const std::string& primary, const std::string& secondary) {
  open_ = true;
  case_id_ = case_id;
  text_ = {primary, secondary};
  message.clear();
  set_field(0);
}

void QuestionEditor::set_field(int f) {
  field_ = f < 0 ? 1 : f > 1 ? 0 : f;
  cursor_ = text_[size_t(field_)].size();  // at the end: typing appends, as in a form
}

QuestionEditor::Outcome QuestionEditor::on_key(int key, int mods) {
  std::string& t = text_[size_t(field_)];
  auto back = [&](size_t p) {
    while (p > 0 && continuation(t[--p])) {
    }
    return p;
  };
  auto forward = [&](size_t p) {
    if (p < t.size()) ++p;
    while (p < t.size() && continuation(t[p])) ++p;
    return p;
  };
  switch (key) {
    case keys::Enter:
    case keys::KpEnter: return Outcome::Confirm;
    case keys::Escape: return Outcome::Cancel;
    case keys::Tab: set_field(field_ + ((mods & keys::ModShift) ? -1 : 1)); break;
    case keys::Up: set_field(field_ - 1); break;
    case keys::Down: set_field(field_ + 1); break;
    case keys::Left: cursor_ = back(cursor_); break;
    case keys::Right: cursor_ = forward(cursor_); break;
    case keys::Home: cursor_ = 0; break;
    case keys::End: cursor_ = t.size(); break;
    case keys::Backspace:
      if (cursor_ > 0) {
        const size_t p = back(cursor_);
        t.erase(p, cursor_ - p);
        cursor_ = p;
      }
      break;
    case keys::Delete:
      if (cursor_ < t.size()) t.erase(cursor_, forward(cursor_) - cursor_);
      break;
    default: break;
  }
  message.clear();
  return Outcome::Editing;
}

void QuestionEditor::on_text(char32_t c) {
  // Control characters and values that are no characters (surrogates, beyond Unicode) are not text.
  if (c < 0x20 || c == 0x7F || (c >= 0x80 && c < 0xA0) || (c >= 0xD800 && c <= 0xDFFF) || c > 0x10FFFF) return;
  const std::string s = utf8_encode(c);
  text_[size_t(field_)].insert(cursor_, s);
  cursor_ += s.size();
  message.clear();
}

}  // namespace fdvr
