// The study author's question editor without a display: typed characters (UTF-8), cursor moves and deletions
// by character, field switching, and what Enter / Escape mean.
#include <gtest/gtest.h>

#include "app/kiosk/question_editor.h"
#include "platform/display/display.h"

namespace fdvr {
namespace {

TEST(QuestionEditor, EditsByCharacterNotByByte) {
  QuestionEditor e;
  e.open("a", "Stenose", "Klick");
  EXPECT_EQ(e.field(), 0);
  EXPECT_EQ(e.cursor(), 7u) << "the cursor starts at the end";
  e.on_text(U' ');
  e.on_text(U'\u2265');  // ≥
  e.on_text(U'\u00FC');  // ü
  e.on_text(U'\U0001F9BB');  // 4 UTF-8 bytes
  e.on_text(U'\n');          // control characters are not text
  e.on_text(U'\x7F');
  EXPECT_EQ(e.text(0), "Stenose \xE2\x89\xA5\xC3\xBC\xF0\x9F\xA6\xBB");
  EXPECT_EQ(utf8_length(e.text(0)), 11u);
  e.on_key(keys::Left, 0);
  e.on_key(keys::Left, 0);
  e.on_key(keys::Backspace, 0);  // removes the ≥ (three bytes), not one byte of it
  EXPECT_EQ(e.text(0), "Stenose \xC3\xBC\xF0\x9F\xA6\xBB");
  e.on_key(keys::Delete, 0);  // the ü
  EXPECT_EQ(e.text(0), "Stenose \xF0\x9F\xA6\xBB");
  e.on_key(keys::Home, 0);
  e.on_text(U'>');
  EXPECT_EQ(e.text(0).substr(0, 2), ">S");
  e.on_key(keys::End, 0);
  e.on_key(keys::Right, 0);  // at the end: stays
  EXPECT_EQ(e.cursor(), e.text(0).size());
  e.on_key(keys::Tab, 0);
  EXPECT_EQ(e.field(), 1);
  e.on_text(U'!');
  EXPECT_EQ(e.text(1), "Klick!");
  e.on_key(keys::Tab, keys::ModShift);
  EXPECT_EQ(e.field(), 0);
  e.on_key(keys::Down, 0);
  EXPECT_EQ(e.field(), 1);
  EXPECT_EQ(e.on_key('F', 0), QuestionEditor::Outcome::Editing) << "letters come as text, not as keys";
  EXPECT_EQ(e.text(1), "Klick!");
  EXPECT_EQ(e.on_key(keys::Enter, 0), QuestionEditor::Outcome::Confirm);
  EXPECT_EQ(e.on_key(keys::KpEnter, 0), QuestionEditor::Outcome::Confirm);
  EXPECT_EQ(e.on_key(keys::Escape, 0), QuestionEditor::Outcome::Cancel);
  for (int i = 0; i < 20; ++i) e.on_key(keys::Backspace, 0);
  EXPECT_EQ(e.text(1), "");
  e.on_key(keys::Backspace, 0);  // nothing left: nothing happens
  EXPECT_EQ(e.cursor(), 0u);
}

}  // namespace
}  // namespace fdvr
