// SQLite storage: records equal the session's, sessions resume in the same order, SIGKILL at any moment
// loses nothing already answered, CSV export is pseudonymized.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "app/study/simulated_reader.h"
#include "app/study/study_db.h"
#include "platform/error.h"

namespace fdvr::study {
Study scripted_study(int rest_every = 0);  // session_test.cpp

namespace {

std::string temp_db(const std::string& name) {
  const std::string p = ::testing::TempDir() + "/" + name + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((p + suffix).c_str());
  return p;
}

Study demo_study() { return load_study(std::string(FOCUSDVR_SOURCE_DIR) + "/config/studies/demo.toml"); }

TEST(StudyDb, StoresWhatTheSessionRecordsAndResumesInOrder) {
  const Study s = scripted_study();
  const std::string path = temp_db("resume");
  std::vector<std::string> order;
  {
    StudyDb db(path);
    OpenedSession o = db.open_session(s, "dr-who", 1234);
    EXPECT_FALSE(o.resumed);
    EXPECT_EQ(o.pseudonym, "R01");
    EXPECT_EQ(o.plan.order, shuffled_case_order(s, 1234));
    order = o.plan.order;
    auto sink = db.recorder(o);
    Session session(s, o.plan, sink.get());
    double clock = 0;
    run_simulated_reader(session, null_model(), 7, clock, 2);  // two cases, then the kiosk closes
    EXPECT_EQ(db.trials().size(), 2u);
  }
  StudyDb db(path);
  OpenedSession o = db.open_session(s, "dr-who", 999);  // the seed of a resumed session is the recorded one
  EXPECT_TRUE(o.resumed);
  EXPECT_EQ(o.plan.seed, 1234u);
  EXPECT_EQ(o.plan.order, order);
  EXPECT_EQ(o.plan.completed, (std::vector<std::string>{order[0], order[1]}));
  auto sink = db.recorder(o);
  Session session(s, o.plan, sink.get());
  EXPECT_EQ(session.current_case()->id, order[2]);
  double clock = 100;
  run_simulated_reader(session, null_model(), 8, clock);
  const auto trials = db.trials();
  ASSERT_EQ(trials.size(), s.cases.size());
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i].case_id, order[i]);
    EXPECT_EQ(trials[i].order_index, int(i));
    EXPECT_EQ(trials[i].reader, "R01");
  }
  EXPECT_EQ(db.open_session(s, "someone-else", 5).pseudonym, "R02");
  EXPECT_THROW(db.open_session(s, "", 5), InputError);
}

TEST(StudyDb, RecordsMatchTheSessionFieldByField) {
  const Study s = scripted_study();
  const std::string path = temp_db("fields");
  StudyDb db(path);
  OpenedSession o = db.open_session(s, "r", 3);
  struct Tee : SessionSink {
    SessionSink* inner;
    std::vector<TrialRecord> seen;
    void record(const SessionEvent& e, const TrialRecord* t) override {
      inner->record(e, t);
      if (t) seen.push_back(*t);
    }
  } tee;
  auto sink = db.recorder(o);
  tee.inner = sink.get();
  Session session(s, o.plan, &tee);
  double clock = 0;
  SimulationModel m = null_model();
  m.fallback.p_take_back = 0.3;
  run_simulated_reader(session, m, 11, clock);
  const auto stored = db.trials();
  ASSERT_EQ(stored.size(), tee.seen.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const TrialRecord &a = stored[i], &b = tee.seen[i];
    EXPECT_EQ(a.case_id, b.case_id);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.final_answer, b.final_answer);
    EXPECT_EQ(a.first_answer, b.first_answer);
    EXPECT_EQ(a.answer_changed, b.answer_changed);
    EXPECT_EQ(a.timeout, b.timeout);
    EXPECT_DOUBLE_EQ(a.answer_time_s, b.answer_time_s);
    EXPECT_EQ(a.click.has_value(), b.click.has_value());
    EXPECT_EQ(a.normalized_distance, b.normalized_distance);
    EXPECT_EQ(a.marking_correct, b.marking_correct);
    EXPECT_EQ(a.control_events, b.control_events);
  }
}

// The child runs simulated readers against the database and, after each case's record has been committed
// (the Session call returned), reports the case id through a pipe. Whatever the moment of the SIGKILL,
// every reported case must be in the database; the session then resumes and completes every case once.
TEST(StudyDb, SigkillMidSessionLosesNothingAnswered) {
  const Study s = demo_study();
  for (int kill_point = 0; kill_point < 6; ++kill_point) {
    SCOPED_TRACE("kill point " + std::to_string(kill_point));
    const std::string path = temp_db("crash" + std::to_string(kill_point));
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      try {
        StudyDb db(path, Durability::Full);
        OpenedSession o = db.open_session(s, "crash-reader", 77);
        struct Reporter : SessionSink {
          SessionSink* inner;
          int fd;
          int events = 0;
          int kill_at;
          void record(const SessionEvent& e, const TrialRecord* t) override {
            ++events;
            if (kill_at >= 0 && events == kill_at) raise(SIGKILL);  // before this event is stored
            inner->record(e, t);
            if (t) {
              const std::string line = t->case_id + "\n";
              if (write(fd, line.data(), line.size()) < 0) _exit(3);
            }
          }
        } reporter;
        auto sink = db.recorder(o);
        reporter.inner = sink.get();
        reporter.fd = fds[1];
        // Even kill points: a deterministic kill just before an event is stored (some finish a case);
        // odd ones: the parent kills at an arbitrary moment while the child keeps writing.
        reporter.kill_at = kill_point % 2 == 0 ? 5 + 7 * kill_point : -1;
        Session session(s, o.plan, &reporter);
        double clock = 0;
        run_simulated_reader(session, thesis_like_model(), 5, clock);
        // A slow reader, for the parent's kill: go over the study again in a second session.
        OpenedSession o2 = db.open_session(s, "slow-reader", 78);
        auto sink2 = db.recorder(o2);
        Session again(s, o2.plan, sink2.get());
        run_simulated_reader(again, thesis_like_model(), 6, clock);
      } catch (...) {
        _exit(2);
      }
      _exit(0);
    }
    close(fds[1]);
    std::string reported;
    if (kill_point % 2 == 1) {
      // Wait until the child has reported a few cases, then kill it wherever it is.
      char c;
      int lines = 0;
      while (lines < 2 * kill_point && read(fds[0], &c, 1) == 1) lines += c == '\n', reported += c;
      usleep(1000 * kill_point);
      kill(child, SIGKILL);
    }
    char buf[256];
    for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) reported.append(buf, std::size_t(n));
    close(fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child ended without the kill, status " << status;

    StudyDb db(path);
    const auto stored = db.trials("demo");
    std::set<std::string> stored_ids;
    for (const auto& t : stored)
      if (t.reader == "R01") stored_ids.insert(t.case_id);
    std::istringstream in(reported);
    for (std::string id; std::getline(in, id);) EXPECT_TRUE(stored_ids.count(id)) << "lost answered case " << id;

    // Resume: same order, continues at the first unanswered case, and in the end every case once.
    OpenedSession o = db.open_session(s, "crash-reader", 1);
    EXPECT_TRUE(o.resumed);
    EXPECT_EQ(o.plan.order, shuffled_case_order(s, 77));
    EXPECT_EQ(o.plan.completed.size(), stored_ids.size());
    auto sink = db.recorder(o);
    Session session(s, o.plan, sink.get());
    double clock = 1000;
    run_simulated_reader(session, thesis_like_model(), 9, clock);
    std::multiset<std::string> final_ids;
    for (const auto& t : db.trials("demo"))
      if (t.reader == "R01") final_ids.insert(t.case_id);
    EXPECT_EQ(final_ids.size(), s.cases.size());
    EXPECT_EQ(std::set<std::string>(final_ids.begin(), final_ids.end()).size(), s.cases.size());
  }
}

TEST(StudyDb, KillDuringCommitRollsBackToTheLastWholeEvent) {
  // A SIGKILL inside SQLite's commit (the commit hook runs mid-COMMIT): the event and its trial record
  // are stored together or not at all.
  const Study s = scripted_study();
  const std::string path = temp_db("commit_kill");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    StudyDb db(path);
    OpenedSession o = db.open_session(s, "r", 5);
    auto sink = db.recorder(o);
    Session session(s, o.plan, sink.get());
    static int commits = 0;
    sqlite3_commit_hook(db.handle(), [](void*) -> int { if (++commits == 6) raise(SIGKILL); return 0; }, nullptr);
    double clock = 0;
    run_simulated_reader(session, null_model(), 1, clock);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  StudyDb db(path);
  // Every stored trial has the event that finished it, and no case has a record without it.
  const auto trials = db.trials();
  const auto events = db.events();
  for (const auto& t : trials) {
    bool finishing = false;
    for (const auto& e : events)
      if (e.event.case_id == t.case_id &&
          (e.event.kind == SessionEvent::ClickGiven || e.event.kind == SessionEvent::TimedOut ||
           (e.event.kind == SessionEvent::AnswerGiven && e.event.text == "no")))
        finishing = true;
    EXPECT_TRUE(finishing) << t.case_id;
  }
  EXPECT_EQ(events.size(), 5u);  // the hook counts from after open_session: 5 events landed, the sixth not
  sqlite3* raw = db.handle();
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(raw, "PRAGMA integrity_check", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "ok");
  sqlite3_finalize(st);
}

TEST(StudyDb, DefaultDatabaseSitsBesideTheStudyFile) {
  EXPECT_EQ(default_database_path("config/studies/demo.toml"), "config/studies/demo.db");
  EXPECT_EQ(default_database_path("study"), "study.db");
  EXPECT_FALSE(is_sqlite_file(std::string(FOCUSDVR_SOURCE_DIR) + "/config/studies/demo.toml"));
}

TEST(StudyDb, CsvExportIsPseudonymizedAndReadsBack) {
  const Study s = scripted_study();
  const std::string path = temp_db("csv");
  StudyDb db(path, Durability::Off);
  for (const char* reader : {"Jane Smith", "john.doe@hospital.example"}) {
    OpenedSession o = db.open_session(s, reader, 17);
    auto sink = db.recorder(o);
    Session session(s, o.plan, sink.get());
    double clock = 0;
    run_simulated_reader(session, null_model(), 3, clock);
  }
  const std::string dir = ::testing::TempDir();
  db.export_csv(dir);
  for (const char* file : {"/trials.csv", "/events.csv"}) {
    std::ifstream in(dir + file);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_THAT(text.str(), ::testing::Not(::testing::HasSubstr("Jane")));
    EXPECT_THAT(text.str(), ::testing::Not(::testing::HasSubstr("john")));
    EXPECT_THAT(text.str(), ::testing::HasSubstr("R01,"));
    EXPECT_THAT(text.str(), ::testing::HasSubstr("R02,"));
    EXPECT_THAT(text.str(), ::testing::Not(::testing::ContainsRegex("[0-9]{4}-[0-9]{2}-[0-9]{2}")));  // no dates
  }
  const auto back = read_trials_csv(dir + "/trials.csv");
  const auto stored = db.trials();
  ASSERT_EQ(back.size(), stored.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].reader, stored[i].reader);
    EXPECT_EQ(back[i].case_id, stored[i].case_id);
    EXPECT_EQ(back[i].final_answer, stored[i].final_answer);
    EXPECT_DOUBLE_EQ(back[i].answer_time_s, stored[i].answer_time_s);
    EXPECT_EQ(back[i].normalized_distance, stored[i].normalized_distance);
    EXPECT_EQ(back[i].marking_correct, stored[i].marking_correct);
  }
  std::ofstream(dir + "/broken.csv") << "reader,case_id\nR01,c0\n";
  EXPECT_THROW(read_trials_csv(dir + "/broken.csv"), InputError);
}

// The analyser's input that is not there says so (not "cannot open", which reads like a permission problem).
TEST(StudyDb, AMissingInputSaysItDoesNotExist) {
  try {
    read_trials_csv("/nonexistent/folder/study.db");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/study.db: does not exist"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fdvr::study
