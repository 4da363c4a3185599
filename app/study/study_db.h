// Crash-safe storage of study sessions in SQLite. Every accepted input is one transaction, committed before
// Session's call returns: a `kill -9` (or power loss, with Durability::Full) loses at most the case on
// screen, whose partial events stay in the log under their run. Sessions resume: the same reader ID on the
// same study continues at the first unanswered case, in the same order.
//
// Why WAL + synchronous=FULL: WAL lets the analyser read while a kiosk writes and makes each commit a
// sequential append. With NORMAL a process kill is already safe (the WAL is in the OS cache) but a power
// cut may drop the last commits; FULL adds one fsync per commit, a few milliseconds at human input rates,
// so the kiosk keeps the stronger guarantee. Off is for simulations only.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/study/session.h"
#include "app/study/study_file.h"

struct sqlite3;

namespace fdvr::study {

enum class Durability { Full, Normal, Off };

struct OpenedSession {
  SessionPlan plan;
  bool resumed = false;
  std::int64_t session_id = 0;
  std::int64_t run_id = 0;  // each start or resume is a new run; events carry it
  std::string pseudonym;    // "R01", "R02", ...: what exports and reports show instead of the reader ID
};

struct EventRow {
  std::string reader;  // pseudonym
  std::string study;
  std::int64_t run_id = 0;
  SessionEvent event;
};

class StudyDb {
 public:
  explicit StudyDb(const std::string& path, Durability durability = Durability::Full);
  ~StudyDb();
  StudyDb(const StudyDb&) = delete;
  StudyDb& operator=(const StudyDb&) = delete;

  // Starts the reader's session on this study, or resumes it. A new session shuffles the cases with
  // `seed` (a random one when empty) and records seed and order. Throws InputError on an empty or
  // unprintable reader ID, or when a resumed order names cases the study no longer has.
  OpenedSession open_session(const Study& study, const std::string& reader_id,
                             std::optional<std::uint64_t> seed = std::nullopt);
  // The sink that commits a session's events; valid while this StudyDb lives.
  std::unique_ptr<SessionSink> recorder(const OpenedSession& opened);

  // Completed trials of all sessions (optionally one study), reader shown as its pseudonym.
  std::vector<TrialRecord> trials(const std::string& study = "") const;
  std::vector<EventRow> events(const std::string& study = "") const;
  // trials.csv and events.csv in `dir`, readers pseudonymized, no wall-clock dates.
  void export_csv(const std::string& dir) const;

  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

 private:
  void exec(const std::string& sql) const;
  sqlite3* db_ = nullptr;
  std::string path_;
};

// Where a study's results go by default: beside the study file, ".toml" replaced by ".db"
// (config/studies/demo.toml -> config/studies/demo.db). The kiosk and the analyser agree on it.
std::string default_database_path(const std::string& study_path);

// True if the file starts with the SQLite header.
bool is_sqlite_file(const std::string& path);
// Reads a trials.csv written by export_csv back.
std::vector<TrialRecord> read_trials_csv(const std::string& path);

}  // namespace fdvr::study
