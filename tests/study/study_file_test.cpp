// Study file parsing (strict, errors name the key), the demo study, and the authoring API.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "app/study/authoring.h"
#include "app/study/study_file.h"
#include "platform/error.h"

namespace fdvr::study {
namespace {

using ::testing::HasSubstr;

const std::string kDemo = std::string(FOCUSDVR_SOURCE_DIR) + "/config/studies/demo.toml";

const char* kMinimal = R"(
[study]
name = "t"
[[case]]
id = "a"
method = "TFBB+DoF/RFBO+"
primary = "Is there a stenosis?"
secondary = "Click on it."
abnormal = true
mark = { patient_mm = [1, 2, 3], screen = [0.25, 0.75] }
tolerance = { diameter = 0.1 }
[case.scene.volume]
source = "phantom:ct-angiography"
)";

std::string error_of(const std::string& text) {
  try {
    parse_study(text, "x.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(MethodCode, ParsesThesisCodesAndRoundTrips) {
  for (const MethodCode& m : thesis_methods()) EXPECT_EQ(parse_method_code(to_string(m), "t"), m);
  const MethodCode m = parse_method_code("DoF+TFBB/RFBO", "t");
  EXPECT_TRUE(m.tfbb && m.dof);
  EXPECT_EQ(m.chroma, Chroma::DiscreteRedBlue);
  EXPECT_EQ(to_string(m), "TFBB+DoF/RFBO");
  EXPECT_EQ(thesis_methods().size(), 7u);
  EXPECT_EQ(thesis_methods().front(), reference_method());
  EXPECT_THROW(parse_method_code("FF", "t"), InputError);
  EXPECT_THROW(parse_method_code("FF/XYZ", "t"), InputError);
  EXPECT_THROW(parse_method_code("tfbb/NCC", "t"), InputError);
}

TEST(StudyFile, ParsesMinimalCaseWithDefaults) {
  const Study s = parse_study(kMinimal, "x.toml");
  ASSERT_EQ(s.cases.size(), 1u);
  const Case& c = s.cases[0];
  EXPECT_EQ(c.method, parse_method_code("TFBB+DoF/RFBO+", "t"));
  EXPECT_EQ(c.time_limit_s, 15.0);  // thesis default
  EXPECT_EQ(c.trial, TrialType::Still);
  EXPECT_EQ(c.tolerance_unit, ToleranceUnit::Screen);
  ASSERT_TRUE(c.mark);
  EXPECT_EQ(c.mark->patient_mm[2], 3.0);
  EXPECT_EQ(c.mark->screen.v, 0.75);
  const toml::table scene = toml::parse(c.scene_toml);
  EXPECT_EQ(scene["volume"]["source"].value_or(std::string()), "phantom:ct-angiography");
}

TEST(StudyFile, ErrorsNameTheKey) {
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = true\ncolour = 1")), HasSubstr("'colour'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "screen = [0.25, 0.75]", "screen = [1.5, 0.75]")),
              HasSubstr("'screen'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "screen = [0.25, 0.75]", "screen = [1.5, 0.75]")), HasSubstr("1.5"));
  EXPECT_THAT(error_of(replaced(kMinimal, "TFBB+DoF/RFBO+", "TFBB/BLUE")), HasSubstr("'method'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "mark = {", "#")), HasSubstr("'mark'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "tolerance = { diameter = 0.1 }", "tolerance = { diameter = -1 }")),
              HasSubstr("'diameter'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "tolerance = { diameter = 0.1 }", "tolerance = { diameter = 1, unit = \"px\" }")),
              HasSubstr("'unit'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = true\ntrial = \"movie\"")), HasSubstr("'trial'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = true\ntime_limit_s = 0")),
              HasSubstr("'time_limit_s'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = \"yes\"")), HasSubstr("'abnormal'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "name = \"t\"", "name = \"t\"\nlang = \"en\"")), HasSubstr("'lang'"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "\n[extra]\n"), HasSubstr("'extra'"));
  EXPECT_THAT(error_of(replaced(kMinimal, "[case.scene.volume]", "scene_file = \"s.toml\"\n[case.scene.volume]")),
              HasSubstr("scene_file"));
  const std::string one = kMinimal;
  EXPECT_THAT(error_of(one + one.substr(one.find("[[case]]"))), HasSubstr("used twice"));
  EXPECT_THAT(error_of("[study\nname = 1"), HasSubstr("line 1"));
  EXPECT_THAT(error_of(replaced(kMinimal, "[study]\nname = \"t\"", "")), HasSubstr("'study'"));
  // Messages also say which case.
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = true\ncolour = 1")), HasSubstr("case 'a'"));
}

TEST(StudyFile, DemoStudyHasEveryThesisMethodOnThePhantom) {
  const Study s = load_study(kDemo);
  std::set<std::string> methods;
  int abnormal = 0, normal = 0, interactive = 0;
  for (const Case& c : s.cases) {
    methods.insert(to_string(c.method));
    (c.abnormal ? abnormal : normal) += 1;
    interactive += c.trial == TrialType::Interactive;
    const toml::table scene = toml::parse(c.scene_toml);
    EXPECT_EQ(scene["volume"]["source"].value_or(std::string()), "phantom:ct-angiography") << c.id;
    // The scene's effects match the method code.
    EXPECT_EQ(scene["effects"]["tfbb"].value_or(false), c.method.tfbb) << c.id;
    EXPECT_EQ(scene["effects"]["dof"].value_or(std::string()) != "off", c.method.dof) << c.id;
  }
  for (const MethodCode& m : thesis_methods()) EXPECT_TRUE(methods.count(to_string(m))) << to_string(m);
  EXPECT_GT(abnormal, 0);
  EXPECT_GT(normal, 0);
  EXPECT_GT(interactive, 0);
}

TEST(StudyFile, RoundTripsThroughTomlText) {
  const Study a = load_study(kDemo);
  const Study b = parse_study(to_toml(a), "round trip");
  ASSERT_EQ(a.cases.size(), b.cases.size());
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    const Case &x = a.cases[i], &y = b.cases[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.method, y.method);
    EXPECT_EQ(x.abnormal, y.abnormal);
    EXPECT_EQ(x.primary_question, y.primary_question);
    EXPECT_EQ(x.mark.has_value(), y.mark.has_value());
    if (x.mark) {
      EXPECT_EQ(x.mark->patient_mm, y.mark->patient_mm);
    }
    EXPECT_EQ(x.tolerance_diameter, y.tolerance_diameter);
    EXPECT_EQ(x.arrow.has_value(), y.arrow.has_value());
    EXPECT_EQ(toml::parse(x.scene_toml), toml::parse(y.scene_toml)) << x.id;
  }
}

TEST(Authoring, SavesEditsAndRemovesCasesAtomically) {
  const std::string path = ::testing::TempDir() + "/authoring_study.toml";
  Study s;
  s.name = "authored";
  CaseDraft d;
  d.method = "TFBB/YFCO";
  d.scene_toml = "[volume]\nsource = \"phantom:ct-angiography\"\n[camera]\nyaw = 30\n";
  d.primary_question = "Is there a thrombus?";
  d.secondary_question = "Mark its centre.";
  d.abnormal = true;
  d.mark = ExpertMark{{28.3, 12.6, -76.9}, {0.4, 0.6}};
  d.tolerance_diameter = 14;
  d.tolerance_unit = ToleranceUnit::Millimetres;
  const std::string id = add_case(s, d);
  EXPECT_EQ(id, "case-001");
  d.abnormal = false;
  d.mark.reset();
  const std::string id2 = add_case(s, d);
  EXPECT_EQ(id2, "case-002");
  save_study_atomic(s, path);

  Study back = load_study(path);
  ASSERT_EQ(back.cases.size(), 2u);
  EXPECT_EQ(toml::parse(back.cases[0].scene_toml)["camera"]["yaw"].value_or(0), 30);
  EXPECT_EQ(back.cases[0].tolerance_unit, ToleranceUnit::Millimetres);

  CaseDraft e = draft_of(back.cases[0]);
  e.tolerance_diameter = 20;
  e.primary_question = "Is there a filling defect?";
  edit_case(back, e);
  remove_case(back, id2);
  save_study_atomic(back, path);
  const Study again = load_study(path);
  ASSERT_EQ(again.cases.size(), 1u);
  EXPECT_EQ(again.cases[0].tolerance_diameter, 20);
  EXPECT_EQ(again.cases[0].primary_question, "Is there a filling defect?");
  EXPECT_FALSE(std::ifstream(path + ".tmp"));  // no leftover temporary

  // What loading would refuse, authoring refuses too, and the file stays as it was.
  CaseDraft bad = d;
  bad.abnormal = true;  // but no mark
  EXPECT_THROW(add_case(back, bad), InputError);
  bad.mark = ExpertMark{{0, 0, 0}, {2.0, 0.5}};  // off screen
  EXPECT_THROW(add_case(back, bad), InputError);
  e.id = "nope";
  EXPECT_THROW(edit_case(back, e), InputError);
  CaseDraft dup = d;
  dup.id = id;
  EXPECT_THROW(add_case(back, dup), InputError);
  CaseDraft no_scene = d;
  no_scene.scene_toml.clear();
  EXPECT_THROW(add_case(back, no_scene), InputError);
  EXPECT_EQ(load_study(path).cases.size(), 1u);
  std::remove(path.c_str());
}

TEST(ScreenDistance, UsesTheShorterSide) {
  EXPECT_DOUBLE_EQ(screen_distance({0, 0}, {0.3, 0.4}, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(screen_distance({0, 0}, {0.5, 0}, 2.0), 1.0);  // wide image: x spans two heights
  EXPECT_DOUBLE_EQ(screen_distance({0, 0}, {0, 0.5}, 0.5), 1.0);  // tall image
}

}  // namespace
}  // namespace fdvr::study

namespace fdvr::study {
namespace {

// Interactive cases may rock the view (motion parallax); the key round-trips, and a still case refuses it.
TEST(StudyFile, InteractiveCasesCanRock) {
  const std::string rocking =
      replaced(kMinimal, "abnormal = true", "abnormal = true\ntrial = \"interactive\"\nrocking = true");
  const Study s = parse_study(rocking, "x.toml");
  ASSERT_EQ(s.cases.size(), 1u);
  EXPECT_TRUE(s.cases[0].rocking);
  EXPECT_TRUE(parse_study(to_toml(s), "again.toml").cases[0].rocking);
  EXPECT_FALSE(parse_study(kMinimal, "x.toml").cases[0].rocking);
  EXPECT_THAT(error_of(replaced(kMinimal, "abnormal = true", "abnormal = true\nrocking = true")),
              HasSubstr("'rocking'"));
  // The case's scene takes the tilted plane of focus like any scene.
  const Study t = parse_study(
      replaced(kMinimal, "[case.scene.volume]", "[case.scene.lens]\ntilt_x_deg = 20\n[case.scene.volume]"), "x.toml");
  EXPECT_NE(t.cases[0].scene_toml.find("tilt_x_deg"), std::string::npos);
}

}  // namespace
}  // namespace fdvr::study

#include "app/study/study_file_edit.h"

namespace fdvr::study {
namespace {

// One case's block is replaced, appended or removed; every other byte of the file stays as written.
TEST(StudyFileEdit, OnlyTheEditedCaseChanges) {
  const std::string head = "# notes of the author\n[study]\nname = \"s\"  # trailing comment\n\n";
  auto block = [](const std::string& id, const std::string& q) {
    return "[[case]]\nid = \"" + id + "\"\nmethod = \"FF/NCC\"\nprimary = \"" + q +
           "\"\nsecondary = \"Where?\"\nabnormal = false\n[case.scene.volume]\nsource = \"phantom:sphere\"\n";
  };
  const std::string text = head + block("a", "A?") + "\n# ---- the second one ----\n" + block("b", "B?");
  Case b = parse_study(text, "t").cases[1];
  b.primary_question = "B, changed?";
  const std::string edited = splice_case(text, "b", case_block(b));
  EXPECT_EQ(edited.substr(0, text.find("[[case]]\nid = \"b\"")), text.substr(0, text.find("[[case]]\nid = \"b\"")))
      << "everything before the edited case, its comment included, is unchanged";
  const Study s = parse_study(edited, "edited");
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[0].primary_question, "A?");
  EXPECT_EQ(s.cases[1].primary_question, "B, changed?");
  // Editing the first case keeps the second case's introducing comment and text.
  Case a = s.cases[0];
  a.primary_question = "A, changed?";
  const std::string e2 = splice_case(edited, "a", case_block(a));
  EXPECT_NE(e2.find("\n# ---- the second one ----\n[[case]]"), std::string::npos) << e2;
  EXPECT_EQ(parse_study(e2, "e2").cases[0].primary_question, "A, changed?");
  // Removing a case removes its block only; appending adds at the end.
  const std::string removed = splice_case(e2, "a", "");
  EXPECT_EQ(removed.rfind(head, 0), 0u) << removed;
  ASSERT_EQ(parse_study(removed, "r").cases.size(), 1u);
  EXPECT_EQ(parse_study(removed, "r").cases[0].id, "b");
  Case c = b;
  c.id = "c";
  EXPECT_EQ(parse_study(splice_case(removed, "", case_block(c)), "c").cases.size(), 2u);
  EXPECT_THROW(splice_case(removed, "zz", ""), InputError);
}

}  // namespace
}  // namespace fdvr::study
