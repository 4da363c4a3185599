// Scripted headless study sessions (the real focusdvr binary, CPU backend, small images) for the ways a
// reader study's data can be wrong although every part "works": a double-click answering twice, inputs
// taken for a screen the reader had not seen yet, an image that is not the one the author framed. Each test
// reads back what the session stored in the SQLite database.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <thread>

#include <filesystem>

#include "app/kiosk/study_pick.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "app/study/study_db.h"
#include "app/study/study_file.h"
#include "child_process.h"
#include "platform/image/image_io.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;
using study::Answer;

const std::string kBin = FOCUSDVR_KIOSK_BIN;

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kScene = R"(
[case.scene.volume]
source = "phantom:ct-angiography"
phantom_size = 48
[case.scene.lens]
n_max = 10
[case.scene.effects]
tfbb = false
[case.scene.quality]
early_termination = 0.5
)";

std::string normal_case(const std::string& id, double limit_s) {
  return "\n[[case]]\nid = \"" + id + "\"\nmethod = \"FF/NCC\"\ntrial = \"still\"\nprimary = \"Abnormal?\"\n" +
         "secondary = \"Click on it.\"\nabnormal = false\ntime_limit_s = " + std::to_string(limit_s) + "\n" + kScene;
}

// Few refinement frames, so that each case converges quickly on two CPU cores.
std::string kiosk_config(const std::string& dir) {
  write(dir + "/kiosk.toml", "[render]\nbackend = \"cpu\"\nrefine_frames = 4\n");
  return dir + "/kiosk.toml";
}

std::vector<std::string> study_args(const std::string& dir, const std::string& study, const std::string& script,
                                    const std::string& size) {
  return {kBin, "--config", kiosk_config(dir), "--display", "headless", "--size", size, "--snapshot-dir", dir,
          "--study", study, "--reader", "r1", "--script", script};
}

#define SKIP_WITHOUT_EGL(rc, log)                                                  \
  if ((rc) == 1 && read_file(log).find("headless display:") != std::string::npos) \
    GTEST_SKIP() << "no headless EGL here (Mesa surfaceless or device platform): " << read_file(log);

// Point 1 of the study's data: a double-click (two presses 120 ms apart, at one place) on "Show image" and
// then on "Yes", at several places along the button row. Whatever each place means on the first screen,
// the second press must not give another answer: no case may be answered within the first half second
// (the double-click on "Show image" must not answer at all), and a "yes" must never become a "no".
TEST(StudyTrust, DoubleClicksNeverAnswerTwice) {
  const std::string dir = temp_dir("study-double-click");
  const std::string path = dir + "/d.toml";
  // Places along the button row at 512x320 (fractions of the window), the show press at 0.45.
  const std::vector<double> xs = {0.2, 0.3, 0.35, 0.42, 0.47};
  std::string cases = "[study]\nname = \"double\"\nimage_aspect = 1.6\n";
  for (size_t i = 0; i < xs.size(); ++i) cases += normal_case("c" + std::to_string(i), 2.5);
  cases += normal_case("guard", 2.5);  // yes, then 120 ms later a press on the image: not a marking click
  write(path, cases);
  const study::Study st = study::load_study(path);
  std::vector<std::string> order;
  {
    study::StudyDb db(study::default_database_path(path));
    order = db.open_session(st, "r1", 7).plan.order;
  }
  std::string script;
  for (size_t i = 0; i < order.size(); ++i) {
    if (order[i] == "guard") {
      script += "converged study.screen_x set 0.45\n+0 study.screen_y set 0.86\n+0 study.tap trigger\n";
      script += "+800 study.screen_x set 0.25\n+0 study.tap trigger\n";                    // yes
      script += "+120 study.screen_x set 0.5\n+0 study.screen_y set 0.45\n+0 study.tap trigger\n";  // too soon
      script += "+700 study.tap trigger\n+2000 study.pointer_u add 0\n";                   // the real click
      continue;
    }
    const double x = xs[size_t(std::stoi(order[i].substr(1)))];
    script += "converged study.screen_x set 0.45\n+0 study.screen_y set 0.86\n+0 study.tap trigger\n+120 study.tap trigger\n";
    script += "+800 study.screen_x set " + std::to_string(x) + "\n+0 study.tap trigger\n+120 study.tap trigger\n";
    script += "+3000 study.pointer_u add 0\n";  // the case times out (2.5 s) unless answered
  }
  write(dir + "/s.script", script);
  Child k = spawn(study_args(dir, path, dir + "/s.script", "512x320"), dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  study::StudyDb db(study::default_database_path(path));
  const auto trials = db.trials("double");
  ASSERT_EQ(trials.size(), xs.size() + 1) << read_file(dir + "/log.txt");
  int yes = 0;
  for (const auto& t : trials) {
    if (t.case_id == "guard") {
      EXPECT_EQ(t.final_answer, Answer::Yes);
      ASSERT_TRUE(t.click) << "the click 0.7 s after the press that answered yes was not taken";
      EXPECT_GT(t.click->t_s - t.answer_time_s, 0.5) << "a press 120 ms after yes was taken as the marking click";
      continue;
    }
    SCOPED_TRACE(t.case_id + " at x " + std::to_string(xs[size_t(std::stoi(t.case_id.substr(1)))]));
    if (t.first_answer != Answer::None) {
      EXPECT_GT(t.answer_time_s, 0.5) << "answered by the double-click on Show image";
    }
    EXPECT_FALSE(t.answer_changed) << "the second click of a double-click changed the answer";
    if (t.first_answer == Answer::Yes) {
      ++yes;
      EXPECT_EQ(t.final_answer, Answer::Yes);
    }
  }
  EXPECT_GE(yes, 1) << "no place of the button row answered yes: the test exercised nothing";
}

// Point 3: between two cases the reader is told at once what happened ("Answer recorded", "Time is up"), and
// a "show image" given before the next case's question is on display (here 50 ms after the answer, as a
// Space pressed while the next case loads) must not start that case: its clock starts only with the show
// given 2.5 s later.
TEST(StudyTrust, NothingCountsForTheNextCaseBeforeItsQuestionIsShown) {
  const std::string dir = temp_dir("study-gap");
  const std::string path = dir + "/g.toml";
  write(path, "[study]\nname = \"gap\"\n" + normal_case("a", 10) + normal_case("b", 10) + normal_case("timeout", 1));
  const study::Study st = study::load_study(path);
  std::vector<std::string> order;
  {
    study::StudyDb db(study::default_database_path(path));
    order = db.open_session(st, "r1", 3).plan.order;
  }
  std::string script;
  for (const std::string& id : order) {
    if (id == "timeout") {
      // Time runs out at 1 s; a show 100 ms later is as early as the one after an answer.
      script += "converged study.show trigger\n+1100 study.show trigger\n+2500 study.pointer_u add 0\n";
    } else {
      script += "converged study.show trigger\n+300 study.no trigger\n+50 study.show trigger\n";
      script += "+2500 study.pointer_u add 0\n";
    }
  }
  // The last case's early show has no next case to start; the session is finished then.
  write(dir + "/s.script", script);
  Child k = spawn(study_args(dir, path, dir + "/s.script", "256x160"), dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const std::string log = read_file(dir + "/log.txt");
  study::StudyDb db(study::default_database_path(path));
  ASSERT_EQ(db.trials("gap").size(), 3u) << log;
  // Each show after the first comes at least 2.5 s after the event that ended the case before.
  double last_end = -1;
  int shows = 0;
  for (const auto& row : db.events("gap")) {
    const study::SessionEvent& e = row.event;
    if (e.kind == study::SessionEvent::ShowImage) {
      ++shows;
      if (last_end >= 0) {
        EXPECT_GT(e.t - last_end, 2.3) << "case " << e.case_id << " was started by a show given before its question";
      }
    }
    if (e.kind == study::SessionEvent::AnswerGiven || e.kind == study::SessionEvent::TimedOut) last_end = e.t;
  }
  EXPECT_EQ(shows, 3);
  // The acknowledgements were put on screen at once, and said the right thing.
  EXPECT_NE(log.find("study: Answer recorded."), std::string::npos) << log;
  EXPECT_NE(log.find("study: Time is up."), std::string::npos) << log;
  int acks = 0;
  for (size_t p = log.find("acknowledgement on screen "); p != std::string::npos;
       p = log.find("acknowledgement on screen ", p + 1)) {
    ++acks;
    const double ms = std::stod(log.substr(p + 26));
    EXPECT_LT(ms, 250) << "the acknowledgement waited for something";
  }
  EXPECT_EQ(acks, 3) << log;
}

// The last frame the kiosk rendered (--frames-out: the image without anything drawn over it).
Image last_frame(const std::string& dir) {
  std::string last;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png" && e.path().string() > last) last = e.path().string();
  return last.empty() ? Image() : read_png(last);
}

// Point 4: the case image is rendered at the study's image_aspect (1.0 here, in a 1.6 window) and nothing
// covers it: the screenshot (with the study screen) contains the rendered frame unchanged, except where
// the case's arrow is, and the arrow lies where the case puts it, in the image's own coordinates.
TEST(StudyTrust, TheCaseImageHasItsAspectAndNothingCoversIt) {
  const std::string dir = temp_dir("study-aspect");
  const std::string path = dir + "/a.toml";
  std::string c = normal_case("look", 10);
  c.insert(c.find("[case.scene.volume]"), "arrow = { from = [0.05, 0.05], to = [0.3, 0.3] }\n");
  write(path, "[study]\nname = \"aspect\"\nimage_aspect = 1.0\n" + c);
  write(dir + "/s.script", "converged study.show trigger\n+800 study.pointer_u add 0\n");
  std::filesystem::create_directories(dir + "/frames");
  std::vector<std::string> a = study_args(dir, path, dir + "/s.script", "320x200");
  a.insert(a.end(), {"--frames-out", dir + "/frames", "--screenshot", dir + "/shot.png"});
  Child k = spawn(a, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const Image f = last_frame(dir + "/frames"), shot = read_png(dir + "/shot.png");
  ASSERT_GT(f.width, 0);
  EXPECT_LE(std::abs(f.width - f.height), 1) << "rendered " << f.width << "x" << f.height << " for image_aspect 1.0";
  ASSERT_EQ(shot.width, 320);
  // Find the frame in the screenshot (1:1, converged); outside the arrow's corner every pixel must match.
  auto u8 = [](float v) { return int(std::lround(std::clamp(v, 0.f, 1.f) * 255)); };
  int found_x = -1, found_y = -1;
  for (int oy = 0; oy + f.height <= shot.height && found_x < 0; ++oy)
    for (int ox = 0; ox + f.width <= shot.width && found_x < 0; ++ox) {
      bool same = true;
      for (int y = 0; y < f.height && same; ++y)
        for (int x = 0; x < f.width && same; ++x) {
          if (x < f.width * 0.4 && y < f.height * 0.4) continue;  // the arrow's corner
          const Vec4& p = f.pixels[size_t(y) * f.width + x];
          const Vec4& q = shot.pixels[size_t(oy + y) * shot.width + ox + x];
          same = std::abs(u8(p.x) - u8(q.x)) <= 2 && std::abs(u8(p.y) - u8(q.y)) <= 2 && std::abs(u8(p.z) - u8(q.z)) <= 2;
        }
      if (same) found_x = ox, found_y = oy;
    }
  ASSERT_GE(found_x, 0) << "the rendered image is not on screen unchanged: something covers it or it is scaled";
  // The arrow's middle (0.175, 0.175 of the image) is drawn in the arrow's yellow.
  const Vec4& m = shot.pixels[size_t(found_y + int(0.175 * f.height)) * shot.width + found_x + int(0.175 * f.width)];
  EXPECT_GT(u8(m.x), 200);
  EXPECT_GT(u8(m.y), 170);
  EXPECT_LT(u8(m.z), 120);
}

// Point 4, the marking: a click at an image point is stored with the surface point under that point of the
// image as rendered at the study's aspect (the test's own pick on the case scene at the frame's size).
TEST(StudyTrust, TheMarkIsInTheImagesOwnCoordinates) {
  const std::string dir = temp_dir("study-mark");
  const std::string path = dir + "/m.toml";
  std::string c = normal_case("mark", 10);
  c.replace(c.find("abnormal = false"), 16,
            "abnormal = true\nmark = { patient_mm = [0.0, 0.0, 0.0], screen = [0.5, 0.5] }\n"
            "tolerance = { diameter = 0.2, unit = \"screen\" }");
  write(path, "[study]\nname = \"mark\"\nimage_aspect = 1.0\n" + c);
  write(dir + "/s.script", "converged study.show trigger\n+600 study.yes trigger\n+700 study.pointer_u set 0.42\n"
                           "+0 study.pointer_v set 0.45\n+0 study.click trigger\n");
  std::filesystem::create_directories(dir + "/frames");
  std::vector<std::string> a = study_args(dir, path, dir + "/s.script", "320x200");
  a.insert(a.end(), {"--frames-out", dir + "/frames"});
  Child k = spawn(a, dir + "/log.txt");
  const int rc = wait_for(k, 300);
  SKIP_WITHOUT_EGL(rc, dir + "/log.txt");
  ASSERT_EQ(rc, 0) << read_file(dir + "/log.txt");
  const Image f = last_frame(dir + "/frames");
  EXPECT_LE(std::abs(f.width - f.height), 1) << "rendered " << f.width << "x" << f.height << " for image_aspect 1.0";
  study::StudyDb db(study::default_database_path(path));
  const auto trials = db.trials("mark");
  ASSERT_EQ(trials.size(), 1u) << read_file(dir + "/log.txt");
  ASSERT_TRUE(trials[0].click);
  EXPECT_DOUBLE_EQ(trials[0].click->screen.u, 0.42);
  EXPECT_TRUE(trials[0].marking_correct);  // 0.094 from the mark: inside the 0.1 radius
  Scene s = parse_scene_text(study::load_study(path).cases[0].scene_toml, path);
  s.quality.width = f.width;
  s.quality.height = f.height;
  for (Material& m : s.tf.materials) m.blur = 1;
  s.effects.dof = "stochastic";  // as the kiosk's view: no effect at aperture 0
  Volume v = load_scene_volume(s);
  const StudyPick want = pick_patient_point(build_render_params(s, v), v, build_transfer_table(s, v), 0.42, 0.45);
  ASSERT_TRUE(want.patient_mm) << "nothing under (0.42, 0.45) of the case view";
  ASSERT_TRUE(trials[0].click->patient_mm);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR((*trials[0].click->patient_mm)[i], (*want.patient_mm)[i], 0.5) << i;
}

double monotonic_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string find_program(const std::vector<std::string>& candidates) {
  for (const std::string& p : candidates)
    if (file_exists(p)) return p;
  return "";
}

// Point 2: a key pressed while a slow frame renders keeps the time it was pressed. The real window backend
// (GLFW) under Xvfb, real key presses through XTest (xdotool), an interactive case whose focus a script keeps
// changing so that frames render back to back at full resolution (about 0.5-0.8 s each on two cores). The answers
// stored for the two keys (Y, then N) must carry the time the test pressed them, not the end of the frame.
TEST(StudyTrust, AKeyPressedDuringASlowFrameKeepsItsTime) {
  const std::string xvfb = find_program({"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"});
  const std::string xdotool = find_program({"/usr/bin/xdotool", "/usr/local/bin/xdotool"});
  if (xvfb.empty() || xdotool.empty()) GTEST_SKIP() << "needs Xvfb and xdotool (scripts/install-deps.sh)";
  const std::string dir = temp_dir("study-stamp");
  int num = 700 + int(getpid() % 200);
  while (file_exists("/tmp/.X11-unix/X" + std::to_string(num))) ++num;
  const std::string disp = ":" + std::to_string(num);
  Child x = spawn({xvfb, disp, "-screen", "0", "1024x768x24", "-nolisten", "tcp"}, dir + "/xvfb.txt");
  for (int i = 0; i < 200 && !file_exists("/tmp/.X11-unix/X" + std::to_string(num)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  struct StopX {
    Child& x;
    ~StopX() { kill(x.pid, SIGTERM), wait_for(x, 10); }
  } stop_x{x};
  if (!file_exists("/tmp/.X11-unix/X" + std::to_string(num))) GTEST_SKIP() << "Xvfb did not start";

  const std::string path = dir + "/k.toml";
  std::string c = normal_case("keys", 60);
  c.replace(c.find("trial = \"still\""), 15, "trial = \"interactive\"");
  c.replace(c.find("phantom_size = 48"), 17, "phantom_size = 128");
  // The per-pixel reference caster: the SIMD full-focus caster would make these frames too fast to test anything.
  c.replace(c.find("early_termination = 0.5"), 23, "early_termination = 1.0\nstep_mm = 0.05\ncpu_caster = \"reference\"");
  write(path, "[study]\nname = \"keys\"\nimage_aspect = 1.0\n" + c);
  // Full resolution also while moving: every frame is a slow one.
  write(dir + "/kiosk.toml", "[render]\nbackend = \"cpu\"\nrefine_frames = 2\nmin_scale = 1.0\nmax_step_factor = 1.0\n");
  std::string script = "converged study.show trigger\n";
  for (int i = 0; i < 60; ++i) script += "+250 focus_distance add 1\n";
  write(dir + "/s.script", script);
  Child k = spawn({kBin, "--config", dir + "/kiosk.toml", "--display", "window", "--size", "800x560", "--study", path,
                   "--reader", "r1", "--script", dir + "/s.script", "--dump-state", dir + "/state.json"},
                  dir + "/log.txt", {"DISPLAY=" + disp});
  struct StopK {
    Child& k;
    ~StopK() { if (k.pid > 0) kill(k.pid, SIGKILL), wait_for(k, 10); }
  } stop_k{k};
  // Wait for the image to be shown (the session stores show_image), then for the focus changes to start.
  const std::string db_path = study::default_database_path(path);
  bool shown = false;
  for (int i = 0; i < 1200 && !shown; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_NE(waitpid(k.pid, nullptr, WNOHANG), k.pid) << read_file(dir + "/log.txt");
    if (!file_exists(db_path)) continue;
    study::StudyDb db(db_path);
    for (const auto& e : db.events("keys")) shown = shown || e.event.kind == study::SessionEvent::ShowImage;
  }
  ASSERT_TRUE(shown) << read_file(dir + "/log.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // The pointer over the window: without a window manager the focus follows it.
  Child mv = spawn({xdotool, "mousemove", "400", "280"}, dir + "/xdo0.txt", {"DISPLAY=" + disp});
  ASSERT_EQ(wait_for(mv, 20), 0) << read_file(dir + "/xdo0.txt");
  auto answers_stored = [&] {
    size_t n = 0;
    study::StudyDb db(db_path);
    for (const auto& e : db.events("keys")) n += e.event.kind == study::SessionEvent::AnswerGiven ? 1 : 0;
    return n;
  };
  // [before, after] the xdotool run of the press that was answered, monotonic seconds. A press that comes while
  // its screen is not yet on display is ignored by design (the guard against answering a screen unseen); when a
  // frame is slower than the pause between the keys (sanitizer builds: 1.3 s), the key is pressed again until it
  // counts, and the stamp is checked against the press that counted.
  std::vector<std::pair<double, double>> pressed;
  for (const char* key : {"y", "n"}) {
    const size_t before = answers_stored();
    for (int attempt = 0; attempt < 5 && answers_stored() == before; ++attempt) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1300));
      const double t0 = monotonic_s();
      Child kp = spawn({xdotool, "key", key}, dir + "/xdo.txt", {"DISPLAY=" + disp});
      ASSERT_EQ(wait_for(kp, 20), 0) << read_file(dir + "/xdo.txt");
      const double t1 = monotonic_s();
      // The answer is stored when the frame in progress ends: wait for it (frames take up to a few seconds).
      for (int i = 0; i < 100 && answers_stored() == before; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (answers_stored() > before) pressed.push_back({t0, t1});
    }
  }
  ASSERT_EQ(pressed.size(), 2u) << "the key presses did not arrive: " << read_file(dir + "/log.txt");
  kill(k.pid, SIGTERM);
  ASSERT_EQ(wait_for(k, 60), 0) << read_file(dir + "/log.txt");
  k.pid = -1;
  std::vector<double> answers;
  study::StudyDb db(db_path);
  for (const auto& e : db.events("keys"))
    if (e.event.kind == study::SessionEvent::AnswerGiven) answers.push_back(e.event.t);
  ASSERT_EQ(answers.size(), 2u) << "the key presses did not arrive: " << read_file(dir + "/log.txt");
  const std::string state = read_file(dir + "/state.json");
  const size_t r = state.find("\"render\"");
  ASSERT_NE(r, std::string::npos) << state;
  const double render_ms = std::stod(state.substr(state.find("\"p50\":", r) + 6));
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_GE(answers[i], pressed[i].first - 0.005) << "key " << i;
    EXPECT_LE(answers[i], pressed[i].second + 0.06) << "key " << i << " stamped " << answers[i] - pressed[i].second
                                                    << " s after it was pressed (frames took " << render_ms << " ms)";
  }
  // The test only shows something when a frame lasts well beyond its tolerance (60 ms): a stamp taken at the
  // end of a frame would then miss it for most key presses.
  EXPECT_GT(render_ms, 120) << "frames too fast on this machine for the test to mean anything";
}

}  // namespace
}  // namespace fdvr
