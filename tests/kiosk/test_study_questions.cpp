// The study author edits a case's questions on screen: the real kiosk in a window (GLFW) under Xvfb, real key
// presses and typed text through XTest (xdotool), the state dump (--dump-state, SIGUSR1) for what is on
// screen, and the study file for what was saved: only the two question lines change.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/study/study_file.h"
#include "child_process.h"

namespace fdvr {
namespace {

using namespace fdvr::testing;

const std::string kBin = FOCUSDVR_KIOSK_BIN;

std::string find_program(std::initializer_list<const char*> paths) {
  for (const char* p : paths)
    if (access(p, X_OK) == 0) return p;
  return "";
}

std::vector<std::string> lines(const std::string& t) {
  std::vector<std::string> out;
  std::istringstream in(t);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

const char* kStudy = R"(# Author's notes: these comments, the order of the keys and the other case stay as written.
[study]
name = "questions"
image_aspect = 1.0

# ---- the case whose questions change ----
[[case]]
id = "a"
method = "FF/NCC"
primary = "Abnormal?"     # the first draft
secondary = "Click on it."
abnormal = false
[case.scene.volume]
source = "phantom:ct-angiography"
phantom_size = 48
[case.scene.effects]
tfbb = false

# ---- another case ----
[[case]]
id = "b"
method = "FF/NCC"
primary = "Is the other one abnormal?"
secondary = "Click."
abnormal = false
[case.scene.volume]
source = "phantom:ct-angiography"
phantom_size = 48
)";

class XServer {
 public:
  XServer(const std::string& xvfb, const std::string& dir) {
    num_ = 600 + int(getpid() % 100);
    while (file_exists("/tmp/.X11-unix/X" + std::to_string(num_))) ++num_;
    x_ = spawn({xvfb, display(), "-screen", "0", "1024x768x24", "-nolisten", "tcp"}, dir + "/xvfb.txt");
    for (int i = 0; i < 200 && !up(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ~XServer() { kill(x_.pid, SIGTERM), wait_for(x_, 10); }
  bool up() const { return file_exists("/tmp/.X11-unix/X" + std::to_string(num_)); }
  std::string display() const { return ":" + std::to_string(num_); }

 private:
  int num_;
  Child x_;
};

TEST(StudyKioskAuthor, QuestionsEditedOnScreenAreSavedInPlace) {
  const std::string xvfb = find_program({"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"});
  const std::string xdotool = find_program({"/usr/bin/xdotool", "/usr/local/bin/xdotool"});
  if (xvfb.empty() || xdotool.empty()) GTEST_SKIP() << "needs Xvfb and xdotool (scripts/install-deps.sh)";
  const std::string dir = temp_dir("study-questions");
  XServer x(xvfb, dir);
  if (!x.up()) GTEST_SKIP() << "Xvfb did not start";
  const std::vector<std::string> env = {"DISPLAY=" + x.display()};

  const std::string path = dir + "/q.toml", state_path = dir + "/state.json";
  std::ofstream(path) << kStudy;
  std::ofstream(dir + "/kiosk.toml") << "[render]\nbackend = \"cpu\"\nrefine_frames = 2\n";
  Child k = spawn({kBin, "--config", dir + "/kiosk.toml", "--display", "window", "--size", "640x400", "--study", path,
                   "--author", "--dump-state", state_path},
                  dir + "/log.txt", env);
  struct StopK {
    Child& k;
    ~StopK() { if (k.pid > 0) kill(k.pid, SIGKILL), wait_for(k, 10); }
  } stop_k{k};
  // The state as the kiosk has it now: SIGUSR1 writes the dump once the input before it has been applied.
  auto state = [&] {
    std::remove(state_path.c_str());
    kill(k.pid, SIGUSR1);
    for (int i = 0; i < 400 && !file_exists(state_path); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    return nlohmann::json::parse(read_file(state_path), nullptr, false);
  };
  auto xdo = [&](std::vector<std::string> args) {
    args.insert(args.begin(), xdotool);
    Child c = spawn(args, dir + "/xdo.txt", env);
    ASSERT_EQ(wait_for(c, 30), 0) << read_file(dir + "/xdo.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  };
  nlohmann::json s;
  for (int i = 0; i < 240; ++i) {  // the first case on screen, refined
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    ASSERT_NE(waitpid(k.pid, nullptr, WNOHANG), k.pid) << read_file(dir + "/log.txt");
    if (read_file(dir + "/log.txt").find("display: window") == std::string::npos) continue;
    s = state();
    if (s.is_object() && s.value("converged", false)) break;
  }
  ASSERT_TRUE(s.is_object() && s.value("converged", false)) << read_file(dir + "/log.txt");
  ASSERT_EQ(s["mode"]["banner"], "Abnormal?");
  const double focus = s["controls"]["focus_distance"], roll = s["controls"]["camera.roll"];

  xdo({"mousemove", "320", "200"});  // without a window manager the keyboard focus follows the pointer
  xdo({"key", "ctrl+e"});
  s = state();
  ASSERT_EQ(s["mode"]["editor"], "open") << read_file(dir + "/log.txt");
  EXPECT_EQ(s["mode"]["editor_primary"], "Abnormal?");
  // An empty question is refused, and the file stays as it was.
  xdo({"key", "--delay", "20", "BackSpace", "BackSpace", "BackSpace", "BackSpace", "BackSpace", "BackSpace",
       "BackSpace", "BackSpace", "BackSpace", "BackSpace", "Return"});
  s = state();
  EXPECT_EQ(s["mode"]["editor"], "open");
  EXPECT_NE(s["mode"]["editor_message"].get<std::string>().find("empty"), std::string::npos) << s["mode"].dump();
  EXPECT_EQ(read_file(path), kStudy);
  // Typed text: letters that are kiosk keys (F focus, Q roll, V, A, Z), quotes, a backslash; then characters
  // beyond ASCII (xdotool maps each to a spare key code: slowly, so that the kiosk reads it before the map
  // changes, and followed by an ASCII one in the same run, after which the map goes back).
  xdo({"type", "--delay", "40", "Focus: is the \"AVM\" nidus at C:\\QVAZ"});
  xdo({"type", "--delay", "300", "\xC3\xA9\xE2\x89\xA5?"});  // é, ≥, ?
  xdo({"key", "Tab", "End"});
  xdo({"type", "--delay", "40", " Then press Q."});
  s = state();
  const std::string primary = "Focus: is the \"AVM\" nidus at C:\\QVAZ\xC3\xA9\xE2\x89\xA5?";
  const std::string secondary = "Click on it. Then press Q.";
  EXPECT_EQ(s["mode"]["editor_primary"], primary) << "typed text lost or changed";
  EXPECT_EQ(s["mode"]["editor_secondary"], secondary);
  EXPECT_EQ(s["controls"]["focus_distance"], focus) << "F reached the kiosk's focus control";
  EXPECT_EQ(s["controls"]["camera.roll"], roll) << "Q reached the kiosk's roll control";
  xdo({"key", "Return"});
  s = state();
  EXPECT_EQ(s["mode"]["editor"], "closed");
  EXPECT_EQ(s["mode"]["banner"], primary) << "the question band shows the new question at once";
  EXPECT_NE(s["mode"]["status"].get<std::string>().find("After yes: " + secondary), std::string::npos)
      << s["mode"].dump();
  kill(k.pid, SIGTERM);
  ASSERT_EQ(wait_for(k, 60), 0) << read_file(dir + "/log.txt");
  k.pid = -1;

  // The file: the two question values changed in their lines (the comment after the first stays), nothing else.
  const std::string text = read_file(path);
  const study::Study st = study::load_study(path);
  ASSERT_EQ(st.cases.size(), 2u);
  EXPECT_EQ(st.cases[0].primary_question, primary);
  EXPECT_EQ(st.cases[0].secondary_question, secondary);
  EXPECT_EQ(st.cases[1].primary_question, "Is the other one abnormal?");
  const std::vector<std::string> before = lines(kStudy), after = lines(text);
  ASSERT_EQ(before.size(), after.size()) << text;
  std::vector<std::string> changed;
  for (size_t i = 0; i < before.size(); ++i)
    if (before[i] != after[i]) changed.push_back(after[i]);
  ASSERT_EQ(changed.size(), 2u) << text;
  EXPECT_EQ(changed[0],
            "primary = \"Focus: is the \\\"AVM\\\" nidus at C:\\\\QVAZ\xC3\xA9\xE2\x89\xA5?\"     # the first draft");
  EXPECT_EQ(changed[1], "secondary = \"" + secondary + "\"");
}

}  // namespace
}  // namespace fdvr
