#include "app/study/study_db.h"

#include <sqlite3.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "platform/error.h"
#include "platform/os/atomic_file.h"

namespace fdvr::study {
namespace {

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT OR IGNORE INTO meta VALUES('schema_version', '1');
CREATE TABLE IF NOT EXISTS sessions(
  session_id INTEGER PRIMARY KEY, study TEXT NOT NULL, reader_id TEXT NOT NULL, pseudonym TEXT NOT NULL,
  seed TEXT NOT NULL, case_order TEXT NOT NULL, created_utc TEXT NOT NULL, UNIQUE(study, reader_id));
CREATE TABLE IF NOT EXISTS runs(
  run_id INTEGER PRIMARY KEY, session_id INTEGER NOT NULL REFERENCES sessions(session_id),
  started_utc TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS events(
  event_id INTEGER PRIMARY KEY, run_id INTEGER NOT NULL REFERENCES runs(run_id), order_index INTEGER,
  case_id TEXT, kind TEXT NOT NULL, t REAL, t_rel REAL, text TEXT, value REAL,
  u REAL, v REAL, x REAL, y REAL, z REAL);
CREATE TABLE IF NOT EXISTS trials(
  session_id INTEGER NOT NULL REFERENCES sessions(session_id), case_id TEXT NOT NULL,
  run_id INTEGER NOT NULL REFERENCES runs(run_id), order_index INTEGER NOT NULL, method TEXT NOT NULL,
  abnormal INTEGER NOT NULL, trial_type TEXT NOT NULL, time_limit_s REAL NOT NULL,
  tolerance_diameter REAL NOT NULL, tolerance_unit TEXT NOT NULL, first_answer TEXT NOT NULL,
  final_answer TEXT NOT NULL, answer_changed INTEGER NOT NULL, answer_time_s REAL NOT NULL,
  click_u REAL, click_v REAL, click_x REAL, click_y REAL, click_z REAL, click_time_s REAL,
  timeout TEXT NOT NULL, click_distance REAL, normalized_distance REAL, marking_correct INTEGER NOT NULL,
  control_events INTEGER NOT NULL, PRIMARY KEY(session_id, case_id));
)sql";

const char* kind_name(SessionEvent::Kind k) {
  switch (k) {
    case SessionEvent::ShowImage: return "show_image";
    case SessionEvent::AnswerGiven: return "answer";
    case SessionEvent::ClickGiven: return "click";
    case SessionEvent::ControlChanged: return "control";
    case SessionEvent::TimedOut: return "timeout";
    case SessionEvent::RestBegan: return "rest_begin";
    case SessionEvent::RestEnded: return "rest_end";
  }
  return "?";
}
SessionEvent::Kind kind_from(const std::string& s) {
  for (auto k : {SessionEvent::ShowImage, SessionEvent::AnswerGiven, SessionEvent::ClickGiven,
                 SessionEvent::ControlChanged, SessionEvent::TimedOut, SessionEvent::RestBegan, SessionEvent::RestEnded})
    if (s == kind_name(k)) return k;
  throw InputError("unknown event kind '" + s + "'");
}
Answer answer_from(const std::string& s) { return s == "yes" ? Answer::Yes : s == "no" ? Answer::No : Answer::None; }
Timeout timeout_from(const std::string& s) {
  return s == "primary" ? Timeout::Primary : s == "secondary" ? Timeout::Secondary : Timeout::None;
}

std::string utc_now() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw InputError(std::string("study database: ") + sqlite3_errmsg(db) + " in: " + sql);
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& bind(int i, const std::string& v) { return check(sqlite3_bind_text(s_, i, v.c_str(), int(v.size()), SQLITE_TRANSIENT)); }
  Stmt& bind(int i, double v) { return check(sqlite3_bind_double(s_, i, v)); }
  Stmt& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& bind(int i, int v) { return check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& bind(int i, bool v) { return check(sqlite3_bind_int64(s_, i, v ? 1 : 0)); }
  Stmt& bind(int i, const std::optional<double>& v) {
    return v ? bind(i, *v) : check(sqlite3_bind_null(s_, i));
  }
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw InputError(std::string("study database: ") + sqlite3_errmsg(db_));
  }
  void run() {
    step();
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  std::string text(int c) const {
    const unsigned char* p = sqlite3_column_text(s_, c);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(s_, c); }
  std::optional<double> opt(int c) const {
    if (sqlite3_column_type(s_, c) == SQLITE_NULL) return std::nullopt;
    return real(c);
  }

 private:
  Stmt& check(int rc) {
    if (rc != SQLITE_OK) throw InputError(std::string("study database: ") + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

class Recorder : public SessionSink {
 public:
  Recorder(sqlite3* db, const OpenedSession& o)
      : db_(db),
        session_id_(o.session_id),
        run_id_(o.run_id),
        insert_event_(db, "INSERT INTO events(run_id, order_index, case_id, kind, t, t_rel, text, value, u, v, x, y, z)"
                          " VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?)"),
        insert_trial_(db,
                      "INSERT INTO trials(session_id, case_id, run_id, order_index, method, abnormal, trial_type,"
                      " time_limit_s, tolerance_diameter, tolerance_unit, first_answer, final_answer, answer_changed,"
                      " answer_time_s, click_u, click_v, click_x, click_y, click_z, click_time_s, timeout,"
                      " click_distance, normalized_distance, marking_correct, control_events)"
                      " VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)") {}

  void record(const SessionEvent& e, const TrialRecord* t) override {
    exec("BEGIN IMMEDIATE");
    try {
      std::optional<double> u, v, x, y, z;
      if (e.click) {
        u = e.click->screen.u;
        v = e.click->screen.v;
        if (e.click->patient_mm) {
          x = (*e.click->patient_mm)[0];
          y = (*e.click->patient_mm)[1];
          z = (*e.click->patient_mm)[2];
        }
      }
      insert_event_.bind(1, run_id_).bind(2, e.order_index).bind(3, e.case_id).bind(4, std::string(kind_name(e.kind)))
          .bind(5, e.t).bind(6, e.t_rel).bind(7, e.text).bind(8, e.value).bind(9, u).bind(10, v).bind(11, x)
          .bind(12, y).bind(13, z);
      insert_event_.run();
      if (t) {
        std::optional<double> cu, cv, cx, cy, cz, ct;
        if (t->click) {
          cu = t->click->screen.u;
          cv = t->click->screen.v;
          ct = t->click->t_s;
          if (t->click->patient_mm) {
            cx = (*t->click->patient_mm)[0];
            cy = (*t->click->patient_mm)[1];
            cz = (*t->click->patient_mm)[2];
          }
        }
        insert_trial_.bind(1, session_id_).bind(2, t->case_id).bind(3, run_id_).bind(4, t->order_index)
            .bind(5, t->method).bind(6, t->abnormal).bind(7, std::string(to_string(t->trial)))
            .bind(8, t->time_limit_s).bind(9, t->tolerance_diameter)
            .bind(10, std::string(to_string(t->tolerance_unit))).bind(11, std::string(to_string(t->first_answer)))
            .bind(12, std::string(to_string(t->final_answer))).bind(13, t->answer_changed).bind(14, t->answer_time_s)
            .bind(15, cu).bind(16, cv).bind(17, cx).bind(18, cy).bind(19, cz).bind(20, ct)
            .bind(21, std::string(to_string(t->timeout))).bind(22, t->click_distance)
            .bind(23, t->normalized_distance).bind(24, t->marking_correct).bind(25, t->control_events);
        insert_trial_.run();
      }
      exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

 private:
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw InputError("study database: " + msg);
    }
  }
  sqlite3* db_;
  std::int64_t session_id_, run_id_;
  Stmt insert_event_, insert_trial_;
};

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
std::string csv_num(const std::optional<double>& v) {
  if (!v) return "";
  std::ostringstream os;
  os.precision(17);
  os << *v;
  return os.str();
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      rows.back().push_back(field), field.clear();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      rows.back().push_back(field), field.clear();
      rows.emplace_back();
    } else {
      field += c;
      any = true;
    }
  }
  if (!field.empty() || !rows.back().empty()) rows.back().push_back(field);
  while (!rows.empty() && (rows.back().empty() || (rows.back().size() == 1 && rows.back()[0].empty()))) rows.pop_back();
  (void)any;
  return rows;
}

const char* kTrialColumns[] = {"reader", "study", "case_id", "method", "order_index", "abnormal", "trial",
                               "time_limit_s", "tolerance_diameter", "tolerance_unit", "first_answer",
                               "final_answer", "answer_changed", "answer_time_s", "click_u", "click_v", "click_x",
                               "click_y", "click_z", "click_time_s", "timeout", "click_distance",
                               "normalized_distance", "marking_correct", "control_events"};

}  // namespace

StudyDb::StudyDb(const std::string& path, Durability durability) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw InputError(path + ": cannot open the study database: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    exec("PRAGMA journal_mode=WAL");
    exec(durability == Durability::Full ? "PRAGMA synchronous=FULL"
         : durability == Durability::Normal ? "PRAGMA synchronous=NORMAL" : "PRAGMA synchronous=OFF");
    exec("PRAGMA foreign_keys=ON");
    exec(kSchema);
  } catch (const InputError& e) {
    sqlite3_close(db_);
    throw InputError(path + ": " + e.what());
  }
}

StudyDb::~StudyDb() { sqlite3_close(db_); }

void StudyDb::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw InputError("study database " + path_ + ": " + msg);
  }
}

OpenedSession StudyDb::open_session(const Study& study, const std::string& reader_id,
                                    std::optional<std::uint64_t> seed) {
  if (reader_id.empty() || reader_id.size() > 64)
    throw InputError("reader ID '" + reader_id + "' must have 1 to 64 characters");
  for (unsigned char c : reader_id)
    if (!std::isgraph(c) && c != ' ') throw InputError("reader ID '" + reader_id + "' has an unprintable character");

  OpenedSession o;
  exec("BEGIN IMMEDIATE");
  try {
    Stmt find(db_, "SELECT session_id, pseudonym, seed, case_order FROM sessions WHERE study=? AND reader_id=?");
    find.bind(1, study.name).bind(2, reader_id);
    if (find.step()) {
      o.resumed = true;
      o.session_id = find.integer(0);
      o.pseudonym = find.text(1);
      o.plan.seed = std::stoull(find.text(2));
      o.plan.order = split_lines(find.text(3));
    } else {
      o.plan.seed = seed ? *seed : (std::uint64_t(std::random_device{}()) << 32) ^ std::random_device{}();
      o.plan.order = shuffled_case_order(study, o.plan.seed);
      // A reader keeps one pseudonym across studies of this database.
      Stmt same(db_, "SELECT pseudonym FROM sessions WHERE reader_id=? LIMIT 1");
      same.bind(1, reader_id);
      if (same.step()) {
        o.pseudonym = same.text(0);
      } else {
        Stmt count(db_, "SELECT COUNT(DISTINCT reader_id) FROM sessions");
        count.step();
        char buf[32];
        std::snprintf(buf, sizeof buf, "R%02lld", static_cast<long long>(count.integer(0) + 1));
        o.pseudonym = buf;
      }
      std::string order;
      for (const auto& id : o.plan.order) order += id + "\n";
      Stmt ins(db_, "INSERT INTO sessions(study, reader_id, pseudonym, seed, case_order, created_utc) VALUES(?,?,?,?,?,?)");
      ins.bind(1, study.name).bind(2, reader_id).bind(3, o.pseudonym).bind(4, std::to_string(o.plan.seed))
          .bind(5, order).bind(6, utc_now());
      ins.run();
      o.session_id = sqlite3_last_insert_rowid(db_);
    }
    Stmt done(db_, "SELECT case_id FROM trials WHERE session_id=? ORDER BY order_index");
    done.bind(1, o.session_id);
    while (done.step()) o.plan.completed.push_back(done.text(0));
    Stmt run(db_, "INSERT INTO runs(session_id, started_utc) VALUES(?,?)");
    run.bind(1, o.session_id).bind(2, utc_now());
    run.run();
    o.run_id = sqlite3_last_insert_rowid(db_);
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  o.plan.reader_id = reader_id;
  for (const auto& id : o.plan.order)
    if (!study.find(id))
      throw InputError(path_ + ": the session of reader '" + reader_id + "' lists case '" + id +
                       "', which study '" + study.name + "' no longer has");
  return o;
}

std::unique_ptr<SessionSink> StudyDb::recorder(const OpenedSession& opened) {
  return std::make_unique<Recorder>(db_, opened);
}

std::vector<TrialRecord> StudyDb::trials(const std::string& study) const {
  Stmt q(db_,
         "SELECT s.pseudonym, t.case_id, t.method, t.order_index, t.abnormal, t.trial_type, t.time_limit_s,"
         " t.tolerance_diameter, t.tolerance_unit, t.first_answer, t.final_answer, t.answer_changed,"
         " t.answer_time_s, t.click_u, t.click_v, t.click_x, t.click_y, t.click_z, t.click_time_s, t.timeout,"
         " t.click_distance, t.normalized_distance, t.marking_correct, t.control_events"
         " FROM trials t JOIN sessions s USING(session_id) WHERE (?1 = '' OR s.study = ?1)"
         " ORDER BY s.session_id, t.order_index");
  q.bind(1, study);
  std::vector<TrialRecord> out;
  while (q.step()) {
    TrialRecord r;
    r.reader = q.text(0);
    r.case_id = q.text(1);
    r.method = q.text(2);
    r.order_index = int(q.integer(3));
    r.abnormal = q.integer(4) != 0;
    r.trial = q.text(5) == "interactive" ? TrialType::Interactive : TrialType::Still;
    r.time_limit_s = q.real(6);
    r.tolerance_diameter = q.real(7);
    r.tolerance_unit = q.text(8) == "mm" ? ToleranceUnit::Millimetres : ToleranceUnit::Screen;
    r.first_answer = answer_from(q.text(9));
    r.final_answer = answer_from(q.text(10));
    r.answer_changed = q.integer(11) != 0;
    r.answer_time_s = q.real(12);
    if (auto u = q.opt(13)) {
      Click c;
      c.screen = {*u, q.real(14)};
      if (auto x = q.opt(15)) c.patient_mm = PatientPoint{*x, q.real(16), q.real(17)};
      c.t_s = q.real(18);
      r.click = c;
    }
    r.timeout = timeout_from(q.text(19));
    r.click_distance = q.opt(20);
    r.normalized_distance = q.opt(21);
    r.marking_correct = q.integer(22) != 0;
    r.control_events = int(q.integer(23));
    out.push_back(r);
  }
  return out;
}

std::vector<EventRow> StudyDb::events(const std::string& study) const {
  Stmt q(db_,
         "SELECT s.pseudonym, s.study, e.run_id, e.order_index, e.case_id, e.kind, e.t, e.t_rel, e.text, e.value,"
         " e.u, e.v, e.x, e.y, e.z FROM events e JOIN runs r USING(run_id) JOIN sessions s USING(session_id)"
         " WHERE (?1 = '' OR s.study = ?1) ORDER BY e.event_id");
  q.bind(1, study);
  std::vector<EventRow> out;
  while (q.step()) {
    EventRow row;
    row.reader = q.text(0);
    row.study = q.text(1);
    row.run_id = q.integer(2);
    SessionEvent& e = row.event;
    e.order_index = int(q.integer(3));
    e.case_id = q.text(4);
    e.kind = kind_from(q.text(5));
    e.t = q.real(6);
    e.t_rel = q.real(7);
    e.text = q.text(8);
    e.value = q.real(9);
    if (auto u = q.opt(10)) {
      Click c;
      c.screen = {*u, q.real(11)};
      if (auto x = q.opt(12)) c.patient_mm = PatientPoint{*x, q.real(13), q.real(14)};
      c.t_s = e.t_rel;
      e.click = c;
    }
    out.push_back(row);
  }
  return out;
}

void StudyDb::export_csv(const std::string& dir) const {
  const std::string trials_path = dir + "/trials.csv", events_path = dir + "/events.csv";
  std::ostringstream tcsv, ecsv;  // built whole, then each file replaced atomically (platform/os/atomic_file.h)
  for (std::size_t i = 0; i < std::size(kTrialColumns); ++i) tcsv << (i ? "," : "") << kTrialColumns[i];
  tcsv << "\n";
  Stmt studies(db_, "SELECT DISTINCT study FROM sessions ORDER BY study");
  while (studies.step()) {
    const std::string study = studies.text(0);
    for (const TrialRecord& r : trials(study)) {
      std::optional<double> cu, cv, cx, cy, cz, ct;
      if (r.click) {
        cu = r.click->screen.u, cv = r.click->screen.v, ct = r.click->t_s;
        if (r.click->patient_mm) cx = (*r.click->patient_mm)[0], cy = (*r.click->patient_mm)[1], cz = (*r.click->patient_mm)[2];
      }
      tcsv << csv_field(r.reader) << ',' << csv_field(study) << ',' << csv_field(r.case_id) << ','
           << csv_field(r.method) << ',' << r.order_index << ',' << int(r.abnormal) << ',' << to_string(r.trial) << ','
           << csv_num(r.time_limit_s) << ',' << csv_num(r.tolerance_diameter) << ',' << to_string(r.tolerance_unit)
           << ',' << to_string(r.first_answer) << ',' << to_string(r.final_answer) << ',' << int(r.answer_changed)
           << ',' << csv_num(r.answer_time_s) << ',' << csv_num(cu) << ',' << csv_num(cv) << ',' << csv_num(cx)
           << ',' << csv_num(cy) << ',' << csv_num(cz) << ',' << csv_num(ct) << ',' << to_string(r.timeout) << ','
           << csv_num(r.click_distance) << ',' << csv_num(r.normalized_distance) << ',' << int(r.marking_correct)
           << ',' << r.control_events << "\n";
    }
  }
  ecsv << "reader,study,run,case_id,order_index,kind,t_rel,text,value,click_u,click_v,click_x,click_y,click_z\n";
  for (const EventRow& row : events()) {
    const SessionEvent& e = row.event;
    std::optional<double> u, v, x, y, z;
    if (e.click) {
      u = e.click->screen.u, v = e.click->screen.v;
      if (e.click->patient_mm) x = (*e.click->patient_mm)[0], y = (*e.click->patient_mm)[1], z = (*e.click->patient_mm)[2];
    }
    ecsv << csv_field(row.reader) << ',' << csv_field(row.study) << ',' << row.run_id << ',' << csv_field(e.case_id)
         << ',' << e.order_index << ',' << kind_name(e.kind) << ',' << csv_num(e.t_rel) << ',' << csv_field(e.text)
         << ',' << csv_num(e.value) << ',' << csv_num(u) << ',' << csv_num(v) << ',' << csv_num(x) << ','
         << csv_num(y) << ',' << csv_num(z) << "\n";
  }
  write_file_atomic(trials_path, tcsv.str(), "the trials export");
  write_file_atomic(events_path, ecsv.str(), "the events export");
}

std::string default_database_path(const std::string& study_path) {
  const std::string ext = ".toml";
  if (study_path.size() > ext.size() && study_path.compare(study_path.size() - ext.size(), ext.size(), ext) == 0)
    return study_path.substr(0, study_path.size() - ext.size()) + ".db";
  return study_path + ".db";
}

bool is_sqlite_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, 16);
  return in.gcount() == 16 && std::memcmp(header, "SQLite format 3", 16) == 0;
}

std::vector<TrialRecord> read_trials_csv(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path + ": does not exist (expected a study database, a study file or a trials.csv export)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open (permissions?)");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto rows = parse_csv(ss.str());
  if (rows.empty()) throw InputError(path + ": empty CSV (expected the header of a trials.csv export)");
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  for (const char* name : kTrialColumns)
    if (!col.count(name)) throw InputError(path + ": column '" + std::string(name) + "' is missing (not a trials.csv export?)");
  std::vector<TrialRecord> out;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    const std::string where = path + " line " + std::to_string(r + 1);
    if (row.size() != rows[0].size()) throw InputError(where + ": has " + std::to_string(row.size()) + " fields, the header " + std::to_string(rows[0].size()));
    auto s = [&](const char* name) { return row[col[name]]; };
    auto num = [&](const char* name) -> std::optional<double> {
      const std::string v = s(name);
      if (v.empty()) return std::nullopt;
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !std::isfinite(d)) throw InputError(where + " column '" + name + "': '" + v + "' is not a number");
      return d;
    };
    auto req = [&](const char* name) {
      auto v = num(name);
      if (!v) throw InputError(where + " column '" + std::string(name) + "' is empty");
      return *v;
    };
    TrialRecord t;
    t.reader = s("reader");
    t.case_id = s("case_id");
    t.method = s("method");
    parse_method_code(t.method, where + " column 'method'");
    t.order_index = int(req("order_index"));
    t.abnormal = req("abnormal") != 0;
    t.trial = s("trial") == "interactive" ? TrialType::Interactive : TrialType::Still;
    t.time_limit_s = req("time_limit_s");
    t.tolerance_diameter = req("tolerance_diameter");
    t.tolerance_unit = s("tolerance_unit") == "mm" ? ToleranceUnit::Millimetres : ToleranceUnit::Screen;
    t.first_answer = answer_from(s("first_answer"));
    t.final_answer = answer_from(s("final_answer"));
    t.answer_changed = req("answer_changed") != 0;
    t.answer_time_s = req("answer_time_s");
    if (auto u = num("click_u")) {
      Click c;
      c.screen = {*u, req("click_v")};
      if (auto x = num("click_x")) c.patient_mm = PatientPoint{*x, req("click_y"), req("click_z")};
      c.t_s = req("click_time_s");
      t.click = c;
    }
    t.timeout = timeout_from(s("timeout"));
    t.click_distance = num("click_distance");
    t.normalized_distance = num("normalized_distance");
    t.marking_correct = req("marking_correct") != 0;
    t.control_events = int(req("control_events"));
    out.push_back(t);
  }
  return out;
}

}  // namespace fdvr::study
