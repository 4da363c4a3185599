// End-to-end study mode: the real focusdvr binary, headless, driven by --script (scripted answers, clicks,
// time-outs, a changed answer, interactive control changes), checked against what lands in the SQLite
// database; kill -9 mid-session and resume; an author-mode script that adds a case.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "app/kiosk/study_layout.h"
#include "app/kiosk/study_pick.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "app/study/study_db.h"
#include "app/study/study_file.h"
#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;
using study::Answer;
using study::Timeout;

const std::string kBin = FOCUSDVR_KIOSK_BIN;

#define SKIP_WITHOUT_EGL(rc, log)                                                  \
  if ((rc) == 1 && read_file(log).find("headless display:") != std::string::npos) \
    GTEST_SKIP() << "no headless EGL here (Mesa surfaceless or device platform): " << read_file(log);

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Small and fast: a 64^3 phantom, 128x96 images, few refinement frames.
const char* kCaseScene = R"(
[case.scene.volume]
source = "phantom:ct-angiography"
phantom_size = 64
[case.scene.lens]
n_max = 10
[case.scene.effects]
tfbb = false
[case.scene.quality]
early_termination = 0.5
)";

std::string study_case(const std::string& id, bool abnormal, bool interactive, double limit_s) {
  std::string s = "\n[[case]]\nid = \"" + id + "\"\nmethod = \"FF/NCC\"\ntrial = \"" +
                  (interactive ? "interactive" : "still") + "\"\nprimary = \"Is there an abnormality?\"\n" +
                  "secondary = \"Click on it.\"\nabnormal = " + (abnormal ? "true" : "false") +
                  "\ntime_limit_s = " + std::to_string(limit_s) + "\n";
  if (abnormal) s += "mark = { patient_mm = [0.0, 0.0, 0.0], screen = [0.5, 0.5] }\n";
  s += "tolerance = { diameter = 0.2, unit = \"screen\" }\n";
  return s + kCaseScene;
}

std::vector<std::string> kiosk_args(const std::string& dir, const std::string& study, const std::string& script) {
  return {kBin, "--display", "headless", "--size", "128x96", "--snapshot-dir", dir, "--study", study, "--reader",
          "reader-7", "--script", script};
}

// Between a line that ends a case and the next case's "converged" line the script waits, so that the next
// case's scene is loaded before "converged" is judged (README: scripts).
const char* kNextCase = "+300 study.pointer_u add 0\nconverged study.show trigger\n";

std::map<std::string, study::TrialRecord> by_case(const std::vector<study::TrialRecord>& trials) {
  std::map<std::string, study::TrialRecord> m;
  for (const auto& t : trials) m[t.case_id] = t;
  return m;
}

long long count_rows(const std::string& db, const std::string& table) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  long long n = -1;
  if (sqlite3_prepare_v2(h, ("SELECT COUNT(*) FROM " + table).c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(h);
  return n;
}

TEST(StudyKiosk, ScriptedSessionProducesTheExpectedRecords) {
  const std::string dir = temp_dir("study-session");
  const std::string path = dir + "/t.toml";
  write(path, "[study]\nname = \"scripted\"\ntime_limit_s = 10\n" + study_case("no-answer", true, false, 10) +
                  study_case("yes-click", true, false, 10) + study_case("changed", true, false, 10) +
                  study_case("primary-timeout", false, false, 1) + study_case("secondary-timeout", true, false, 1.5) +
                  study_case("interactive", true, true, 10));
  const study::Study st = study::load_study(path);
  // The session is opened here with a known seed, so the script can follow the order; the kiosk resumes it.
  std::vector<std::string> order;
  {
    study::StudyDb db(study::default_database_path(path));
    order = db.open_session(st, "reader-7", 12345).plan.order;
  }
  // Each answer waits for "converged" (the image shown, drawn and past the pointer guard), not for a fixed
  // delay after the show press: on a loaded machine the image can take longer than any fixed delay to appear,
  // and a press before it is (rightly) not counted.
  std::string script = "converged study.show trigger\n";
  for (size_t i = 0; i < order.size(); ++i) {
    if (i > 0) script += kNextCase;
    const std::string& id = order[i];
    if (id == "no-answer") script += "+200 focus_distance add 10\nconverged study.no trigger\n";  // still: refused
    if (id == "yes-click")
      script += "converged study.yes trigger\nconverged study.pointer_u set 0.5\n+0 study.pointer_v set 0.5\n"
                "+0 study.click trigger\n";
    if (id == "changed") script += "converged study.yes trigger\nconverged study.no trigger\n";
    if (id == "primary-timeout") script += "+2000 study.pointer_u add 0\n";
    if (id == "secondary-timeout") script += "converged study.yes trigger\n+2500 study.pointer_u add 0\n";
    if (id == "interactive")
      script += "+200 focus_distance add 10\n+200 aperture set 5\n+200 camera.yaw add 10\nconverged study.no trigger\n";
  }
  write(dir + "/s.script", script);
  Child k = spawn(kiosk_args(dir, path, dir + "/s.script"), dir + "/log.txt");
  const int rc = wait_for(k, 400);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");

  study::StudyDb db(study::default_database_path(path));
  const auto trials = db.trials("scripted");
  ASSERT_EQ(trials.size(), order.size()) << read_file(dir + "/log.txt");
  auto t = by_case(trials);
  for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(t[order[i]].order_index, int(i)) << order[i];

  const auto& no = t["no-answer"];
  EXPECT_EQ(no.first_answer, Answer::No);
  EXPECT_EQ(no.final_answer, Answer::No);
  EXPECT_EQ(no.timeout, Timeout::None);
  EXPECT_EQ(no.control_events, 0) << "a still trial took a focus change";
  EXPECT_GT(no.answer_time_s, 0);
  EXPECT_LT(no.answer_time_s, 10);

  const auto& yes = t["yes-click"];
  EXPECT_EQ(yes.final_answer, Answer::Yes);
  ASSERT_TRUE(yes.click);
  EXPECT_DOUBLE_EQ(yes.click->screen.u, 0.5);
  EXPECT_DOUBLE_EQ(yes.click->screen.v, 0.5);
  EXPECT_TRUE(yes.marking_correct);
  EXPECT_NEAR(*yes.normalized_distance, 0.0, 1e-12);
  // The click's patient point is the surface under the image centre of the case's view, as the test's own
  // pick finds it.
  {
    Scene s = parse_scene_text(st.find("yes-click")->scene_toml, path);
    const PixelRect image = study_layout(128, 96, st.image_aspect).image;  // where the kiosk renders the case
    s.quality.width = int(image.width());
    s.quality.height = int(image.height());
    for (Material& m : s.tf.materials) m.blur = 1;
    s.effects.dof = "stochastic";  // as the kiosk's view: no effect at aperture 0
    Volume v = load_scene_volume(s);
    StudyPick want = pick_patient_point(build_render_params(s, v), v, build_transfer_table(s, v), 0.5, 0.5);
    ASSERT_EQ(want.patient_mm.has_value(), yes.click->patient_mm.has_value());
    if (want.patient_mm) {
      for (int a = 0; a < 3; ++a) EXPECT_NEAR((*yes.click->patient_mm)[a], (*want.patient_mm)[a], 0.5) << a;
    }
  }

  const auto& ch = t["changed"];
  EXPECT_EQ(ch.first_answer, Answer::Yes);
  EXPECT_EQ(ch.final_answer, Answer::No);
  EXPECT_TRUE(ch.answer_changed);
  EXPECT_FALSE(ch.click);
  EXPECT_EQ(ch.timeout, Timeout::None);

  const auto& pt = t["primary-timeout"];
  EXPECT_EQ(pt.timeout, Timeout::Primary);
  EXPECT_EQ(pt.final_answer, Answer::None);
  EXPECT_DOUBLE_EQ(pt.answer_time_s, 1.0);  // thesis 5.2.1.3: a primary time-out counts the full limit

  const auto& sc = t["secondary-timeout"];
  EXPECT_EQ(sc.timeout, Timeout::Secondary);
  EXPECT_EQ(sc.final_answer, Answer::Yes);
  EXPECT_FALSE(sc.click);
  EXPECT_FALSE(sc.marking_correct);

  const auto& in = t["interactive"];
  EXPECT_EQ(in.final_answer, Answer::No);
  EXPECT_EQ(in.control_events, 2) << "focus and aperture are logged, the locked camera is not";
  std::multiset<std::string> controls;
  for (const auto& e : db.events("scripted"))
    if (e.event.kind == study::SessionEvent::ControlChanged) {
      EXPECT_EQ(e.event.case_id, "interactive");
      controls.insert(e.event.text);
      if (e.event.text == "aperture") {
        EXPECT_EQ(e.event.value, 5);
      }
    }
  EXPECT_EQ(controls, (std::multiset<std::string>{"aperture", "focus_distance"}));
}

TEST(StudyKiosk, Kill9MidSessionAndResumeLosesNothingAnswered) {
  const std::string dir = temp_dir("study-kill");
  const std::string path = dir + "/k.toml";
  write(path, "[study]\nname = \"kill\"\n" + study_case("c1", false, false, 30) + study_case("c2", false, false, 30) +
                  study_case("c3", false, false, 30) + study_case("c4", false, false, 30));
  const std::string db_path = study::default_database_path(path);
  // Run 1: a new session; two cases answered, the third one on screen when the process dies.
  write(dir + "/a.script", std::string("converged study.show trigger\n+200 study.no trigger\n") + kNextCase +
                               "+200 study.no trigger\n" + kNextCase);
  std::vector<std::string> a = kiosk_args(dir, path, dir + "/a.script");
  a.push_back("--keep-running");
  Child k = spawn(a, dir + "/log1.txt");
  bool ready = false;
  for (int i = 0; i < 3000 && !ready; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (waitpid(k.pid, nullptr, WNOHANG) == k.pid) break;
    if (!std::ifstream(db_path)) continue;
    ready = count_rows(db_path, "trials") == 2 && count_rows(db_path, "events WHERE kind = 'show_image'") == 3;
  }
  if (!ready) {
    const int rc = wait_for(k, 1);
    SKIP_WITHOUT_EGL(rc, dir + "/log1.txt");
    FAIL() << "never reached the third case: " << read_file(dir + "/log1.txt") << " events "
           << count_rows(db_path, "events");
  }
  kill(k.pid, SIGKILL);
  EXPECT_EQ(wait_for(k, 30), -SIGKILL);
  std::vector<study::TrialRecord> before;
  std::vector<std::string> order;
  {
    study::StudyDb db(db_path);
    before = db.trials("kill");
  }
  ASSERT_EQ(before.size(), 2u);

  // Run 2: the same reader resumes at the case that was on screen and finishes.
  write(dir + "/b.script", std::string("converged study.show trigger\n+200 study.no trigger\n") + kNextCase +
                               "+200 study.yes trigger\n+100 study.click trigger\n");
  Child k2 = spawn(kiosk_args(dir, path, dir + "/b.script"), dir + "/log2.txt");
  ASSERT_EQ(wait_for(k2, 300), 0) << read_file(dir + "/log2.txt");
  EXPECT_NE(read_file(dir + "/log2.txt").find("resumed"), std::string::npos) << read_file(dir + "/log2.txt");
  study::StudyDb db(db_path);
  const auto after = db.trials("kill");
  ASSERT_EQ(after.size(), 4u) << read_file(dir + "/log2.txt");
  std::set<std::string> ids;
  for (const auto& t : after) ids.insert(t.case_id);
  EXPECT_EQ(ids, (std::set<std::string>{"c1", "c2", "c3", "c4"}));
  auto got = by_case(after);
  for (const auto& b : before) {  // what was answered before the kill is there, unchanged
    const auto& g = got[b.case_id];
    EXPECT_EQ(g.order_index, b.order_index);
    EXPECT_EQ(g.final_answer, b.final_answer);
    EXPECT_DOUBLE_EQ(g.answer_time_s, b.answer_time_s);
  }
  std::set<int> positions;
  for (const auto& t : after) positions.insert(t.order_index);
  EXPECT_EQ(positions, (std::set<int>{0, 1, 2, 3}));
  EXPECT_EQ(count_rows(db_path, "sessions"), 1);
  EXPECT_EQ(count_rows(db_path, "runs"), 2);
  // The killed case's show stays in the log under run 1; its trial was recorded once, in run 2.
  EXPECT_EQ(count_rows(db_path, "events WHERE kind = 'show_image'"), 5);
}

TEST(StudyKiosk, AuthorScriptAddsACaseThatParses) {
  const std::string dir = temp_dir("study-author");
  const std::string path = dir + "/a.toml";
  const std::string comment = "# The author's own notes stay where they are.\n";
  write(path, comment + "[study]\nname = \"authored\"\n" + study_case("original", false, false, 15));
  // Change the view, mark the image centre, size the circle, save as a new case, delete the original.
  write(dir + "/author.script",
        "0 aperture set 4\n0 camera.yaw add 30\n0 study.author.trial set 1\n"
        "converged study.pointer_u set 0.5\n+0 study.pointer_v set 0.5\n+0 study.author.mark trigger\n"
        "+0 study.author.circle set 12\n+0 study.author.new trigger\n"
        "+100 study.author.select set 0\n+0 study.author.delete trigger\n+100 study.author.delete trigger\n");
  std::vector<std::string> a = {kBin, "--display", "headless", "--size", "128x96", "--snapshot-dir", dir, "--study",
                                path, "--author", "--script", dir + "/author.script"};
  Child k = spawn(a, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const study::Study s = study::load_study(path);  // the saved file parses
  // Edited in place: the comment is still there, and the author's window size is not in the case.
  const std::string text = read_file(path);
  EXPECT_EQ(text.rfind(comment, 0), 0u) << text;
  EXPECT_EQ(text.find("width = "), std::string::npos) << text;
  ASSERT_EQ(s.cases.size(), 1u) << read_file(dir + "/log.txt");
  const study::Case& c = s.cases[0];
  EXPECT_EQ(c.id, "case-002");
  EXPECT_EQ(c.method_text, "DoF/NCC");
  EXPECT_EQ(c.trial, study::TrialType::Interactive);
  EXPECT_EQ(c.tolerance_unit, study::ToleranceUnit::Millimetres);
  EXPECT_EQ(c.tolerance_diameter, 12);
  Scene scene = parse_scene_text(c.scene_toml, path);  // its scene parses too, with the author's view
  EXPECT_EQ(scene.lens.aperture_mm, 4.f);
  EXPECT_NEAR(scene.camera.yaw_deg, 30.f, 1e-4);
  EXPECT_EQ(scene.volume.phantom_size, 64);
  ASSERT_TRUE(c.abnormal) << "nothing opaque under the image centre? " << read_file(dir + "/log.txt");
  ASSERT_TRUE(c.mark);
  EXPECT_DOUBLE_EQ(c.mark->screen.u, 0.5);
  // The saved scene reproduces the view: the pick under the mark's screen point is the stored patient point.
  const PixelRect image = study_layout(128, 96, s.image_aspect).image;  // the author's view is the study's image
  scene.quality.width = int(image.width());
  scene.quality.height = int(image.height());
  Volume v = load_scene_volume(scene);
  StudyPick again = pick_patient_point(build_render_params(scene, v), v, build_transfer_table(scene, v), 0.5, 0.5);
  ASSERT_TRUE(again.patient_mm);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR((*again.patient_mm)[i], c.mark->patient_mm[i], 0.5) << i;
}

TEST(StudyKiosk, HeadlessWithoutReaderIsAnInputError) {
  const std::string dir = temp_dir("study-noreader");
  const std::string path = dir + "/n.toml";
  write(path, "[study]\nname = \"n\"\n" + study_case("c1", false, false, 15));
  Child k = spawn({kBin, "--display", "headless", "--size", "64x48", "--study", path}, dir + "/log.txt");
  EXPECT_EQ(wait_for(k, 60), 2);
  EXPECT_NE(read_file(dir + "/log.txt").find("--reader"), std::string::npos) << read_file(dir + "/log.txt");
}

}  // namespace
}  // namespace fdvr
