// Questions edited on screen (author mode) are written into the study file in place: the value's TOML
// escaping is checked against toml++ (an independent parser), and the file around the value against the
// original text byte for byte.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include <toml++/toml.h>

#include "app/study/authoring.h"
#include "app/study/study_file.h"
#include "app/study/study_file_edit.h"
#include "platform/error.h"

namespace fdvr::study {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> lines(const std::string& t) {
  std::vector<std::string> out;
  std::istringstream in(t);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Strings an author may type (or paste into the file): quotes, backslashes, TOML's escapes, control
// characters, Latin-1, symbols and characters beyond the Basic Multilingual Plane.
const std::vector<std::string> kAwkward = {
    "Is there a \"string-of-beads\" sign?",
    "C:\\path\\to\\nowhere \\n is not a newline",
    "two\nlines\tand a tab",
    std::string("bell \x07, escape \x1b and DEL \x7f"),
    "Stenose \xE2\x89\xA5 50 % der A. carotis interna? \xC3\xBC\xC3\xA9\xC3\x9F \xE6\x97\xA5\xE6\x9C\xAC",
    "emoji \xF0\x9F\xA9\xBB ok",
    "'single' and \"\"\"triple\"\"\" quotes",
    "",
};

TEST(QuestionEdit, EscapedValuesReadBackThroughToml) {
  for (const std::string& v : kAwkward) {
    const std::string literal = toml_basic_string(v);
    toml::table t = toml::parse("k = " + literal);
    EXPECT_EQ(t["k"].value<std::string>(), v) << literal;
    EXPECT_EQ(literal.find('\n'), std::string::npos) << "one line: " << literal;
  }
  EXPECT_EQ(toml_basic_string("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
  EXPECT_EQ(toml_basic_string("\x01"), "\"\\u0001\"");
  EXPECT_EQ(toml_basic_string("\xC3\xA9"), "\"\xC3\xA9\"") << "UTF-8 stays as it is";
  for (const char* bad : {"\xC3", "\xC3\x28", "\xE2\x82", "\xED\xA0\x80", "\xC0\xAF", "\xF4\x90\x80\x80", "\xFF"})
    EXPECT_THROW(toml_basic_string(bad), InputError) << "not UTF-8, byte 1: " << int(bad[0] & 0xFF);
}

const std::string kFile =
    "# Demo study: the author's notes\n"
    "[study]\n"
    "name = \"q\"   # the name keys the sessions\n"
    "\n"
    "# ---- first ----\n"
    "[[case]]\n"
    "id = \"a\"\n"
    "method = \"FF/NCC\"\n"
    "primary = \"Is there a stenosis?\"   # asked with the image hidden\n"
    "secondary = 'Click on the narrowest part.'\n"
    "abnormal = false\n"
    "[case.scene.volume]\n"
    "source = \"phantom:sphere\"\n"
    "\n"
    "# ---- second ----\n"
    "[[case]]\n"
    "id = \"b\"\n"
    "method = \"DoF/NCC\"\n"
    "\"primary\" = \"An \\\"old\\\" question?\"\n"
    "secondary = \"\"\"\n"
    "Click on it,\n"
    "please.\"\"\"\n"
    "abnormal = false\n"
    "[case.scene.volume]\n"
    "source = \"phantom:sphere\"\n"
    "# primary = \"a comment in a sub-table is not the case's key\"\n";

TEST(QuestionEdit, OnlyTheQuestionsLineChanges) {
  ASSERT_EQ(parse_study(kFile, "q").cases.size(), 2u);
  for (const std::string& v : kAwkward) {
    if (v.empty()) continue;  // the file format refuses an empty question
    for (const char* id : {"a", "b"}) {
      const std::string edited = set_case_string(kFile, id, "primary", v);
      const Study s = parse_study(edited, "edited");
      EXPECT_EQ(s.find(id)->primary_question, v);
      // Everything else as it was: the same lines but one, and in that line the key and the comment.
      const std::vector<std::string> before = lines(kFile), after = lines(edited);
      ASSERT_EQ(before.size(), after.size()) << edited;
      int changed = 0;
      for (size_t i = 0; i < before.size(); ++i)
        if (before[i] != after[i]) {
          ++changed;
          const bool a = std::string(id) == "a";
          EXPECT_EQ(after[i].rfind(a ? "primary = \"" : "\"primary\" = \"", 0), 0u) << after[i];
          if (a) {
            EXPECT_THAT(after[i], ::testing::EndsWith("\"   # asked with the image hidden"));
          }
        }
      EXPECT_EQ(changed, 1) << edited;
      const Case* other = s.find(std::string(id) == "a" ? "b" : "a");
      EXPECT_EQ(other->primary_question, std::string(id) == "a" ? "An \"old\" question?" : "Is there a stenosis?");
    }
  }
}

TEST(QuestionEdit, LiteralAndMultiLineValuesAreReplacedWhole) {
  const std::string v = "Where is it?";
  const std::string a = set_case_string(kFile, "a", "secondary", v);  // a 'literal' string
  EXPECT_EQ(parse_study(a, "a").find("a")->secondary_question, v);
  EXPECT_EQ(lines(a).size(), lines(kFile).size());
  const std::string b = set_case_string(kFile, "b", "secondary", v);  // a """multi-line""" string
  EXPECT_EQ(parse_study(b, "b").find("b")->secondary_question, v);
  const std::string was = "secondary = \"\"\"\nClick on it,\nplease.\"\"\"\n";
  const size_t at = kFile.find(was);
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(b, kFile.substr(0, at) + "secondary = \"Where is it?\"\n" + kFile.substr(at + was.size()));
}

TEST(QuestionEdit, AMissingKeyGetsItsOwnLineAndBadTargetsAreRefused) {
  const std::string t = "[[case]]\nid = \"x\"\nprimary_note = \"not it\"\n[case.scene]\nprimary = 1\n";
  const std::string e = set_case_string(t, "x", "primary", "Q?");
  EXPECT_EQ(e, "[[case]]\nid = \"x\"\nprimary = \"Q?\"\nprimary_note = \"not it\"\n[case.scene]\nprimary = 1\n");
  try {
    set_case_string(kFile, "zz", "primary", "Q?");
    ADD_FAILURE() << "a case that is not there";
  } catch (const InputError& err) {
    EXPECT_THAT(err.what(), HasSubstr("no case 'zz'"));
  }
  EXPECT_THROW(set_case_string("[[case]]\nid = \"x\"\nprimary = 3\n", "x", "primary", "Q?"), InputError);
  EXPECT_THROW(set_case_string(kFile, "a", "primary", "\xC3"), InputError);
}

TEST(QuestionEdit, BlankOverlongAndMultiLineQuestionsAreRefused) {
  EXPECT_EQ(question_problem("Is there an aneurysm?"), "");
  EXPECT_THAT(question_problem(""), HasSubstr("empty"));
  EXPECT_THAT(question_problem("   \t "), HasSubstr("empty"));
  EXPECT_THAT(question_problem("two\nlines"), HasSubstr("one line"));
  EXPECT_EQ(question_problem(std::string(kMaxQuestionChars, 'x')), "");
  EXPECT_THAT(question_problem(std::string(kMaxQuestionChars + 1, 'x')), HasSubstr("too long"));
  std::string umlauts;  // characters, not bytes, count
  for (size_t i = 0; i < kMaxQuestionChars; ++i) umlauts += "\xC3\xBC";
  EXPECT_EQ(question_problem(umlauts), "");
  EXPECT_EQ(trim_question("  Is it?  "), "Is it?");
}

}  // namespace
}  // namespace fdvr::study
