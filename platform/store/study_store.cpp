// The study store: files in root/studies/<StudyInstanceUID>/<SeriesInstanceUID>/<SOPInstanceUID>.dcm, an index
// in root/index.db (SQLite, WAL, synchronous=FULL), partial writes only ever in root/incoming/ (cleared at open),
// and the once-at-arrival parse of each ready series in root/cache/<SeriesInstanceUID>.vol.
//
// Order of an add: write root/incoming/<random>.part, fsync it, rename into the series folder, fsync that folder
// (and its parents when they were just made), then commit the index row. Only then is the instance reported
// stored. A crash before the rename leaves only a .part (removed at the next open); a crash between the rename and
// the commit leaves a whole file that the next open indexes (reconcile). So an acknowledged instance is always
// there, and no partial file is ever in a series folder.
#include "platform/store/study_store.h"

#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <spdlog/spdlog.h>

#include "platform/error.h"
#include "platform/io/value_mapping.h"
#include "platform/store/instance_header.h"

namespace fdvr::store {

const char* state_name(SeriesState s) { return s == SeriesState::Ready ? "ready" : "receiving"; }

namespace {

namespace fs = std::filesystem;

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open " + path);
  const int r = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (r != 0) throw std::system_error(e, std::generic_category(), "fsync " + path);
}

// Writes all of `bytes` to a new file and fsyncs it; false with errno set on any failure (the file is removed).
bool write_file_synced(const std::string& path, const char* bytes, std::size_t n) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  std::size_t at = 0;
  bool ok = true;
  while (at < n) {
    const ssize_t w = ::write(fd, bytes + at, n - at);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      if (w == 0) errno = ENOSPC;
      ok = false;
      break;
    }
    at += std::size_t(w);
  }
  if (ok && ::fsync(fd) != 0) ok = false;
  const int e = errno;
  if (::close(fd) != 0 && ok) ok = false;
  if (!ok) {
    ::unlink(path.c_str());
    errno = e;
  }
  return ok;
}

bool pid_alive(long long pid) { return pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM); }

class Sql {
 public:
  explicit Sql(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
      std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw InputError(path + ": cannot open the store index (" + why + ")");
    }
    sqlite3_busy_timeout(db_, 10000);
  }
  ~Sql() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string why = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("store index: " + why + " in: " + sql.substr(0, 80));
    }
  }
  sqlite3* db() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(Sql& sql, const char* text) : db_(sql.db()) {
    if (sqlite3_prepare_v2(db_, text, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("store index: ") + sqlite3_errmsg(db_));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), int(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt& bind(int i, int v) { return bind(i, (long long)v); }
  bool step() {
    const int r = sqlite3_step(s_);
    if (r == SQLITE_ROW) return true;
    if (r == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("store index: ") + sqlite3_errmsg(db_));
  }
  void run() { step(); }
  std::string text(int c) {
    const unsigned char* t = sqlite3_column_text(s_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  double real(int c) { return sqlite3_column_double(s_, c); }
  long long integer(int c) { return sqlite3_column_int64(s_, c); }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS studies(
  study_uid TEXT PRIMARY KEY, patient_name TEXT, patient_id TEXT, study_date TEXT, study_time TEXT,
  description TEXT, accession TEXT, last_viewed REAL NOT NULL DEFAULT 0, open_pid INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS series(
  series_uid TEXT PRIMARY KEY, study_uid TEXT NOT NULL, modality TEXT, description TEXT, body_part TEXT,
  series_number INTEGER, state TEXT NOT NULL, last_arrival REAL NOT NULL);
CREATE TABLE IF NOT EXISTS instances(
  sop_uid TEXT PRIMARY KEY, series_uid TEXT NOT NULL, file TEXT NOT NULL, bytes INTEGER NOT NULL,
  frames INTEGER NOT NULL, arrived REAL NOT NULL);
CREATE INDEX IF NOT EXISTS instances_by_series ON instances(series_uid);
CREATE INDEX IF NOT EXISTS series_by_study ON series(study_uid);
)";

class SqliteStudyStore final : public StudyStore {
 public:
  explicit SqliteStudyStore(const StoreConfig& c) : cfg_(c) {
    prepare_folder();
    const std::string db_path = cfg_.root + "/index.db";
    const bool had_index = fs::exists(db_path);
    try {
      open_index(db_path);
    } catch (const std::exception& e) {
      // A damaged index is rebuilt from the files, which are the truth.
      spdlog::warn("store {}: the index is unreadable ({}); rebuilding it from the files", cfg_.root, e.what());
      sql_.reset();
      for (const char* tail : {"", "-wal", "-shm"}) fs::remove(db_path + tail);
      open_index(db_path);
      rebuild_locked();
      return;
    }
    if (!had_index) rebuild_locked();
    else reconcile_locked();
  }

  std::vector<StudyInfo> studies() override {
    std::lock_guard<std::mutex> lock(mu_);
    update_states_locked();
    std::vector<StudyInfo> out;
    Stmt q(*sql_, R"(SELECT s.study_uid, s.study_date, s.study_time, s.description, s.accession, s.patient_name,
        s.patient_id, s.last_viewed, s.open_pid,
        (SELECT COUNT(*) FROM series r WHERE r.study_uid = s.study_uid),
        (SELECT COUNT(*) FROM instances i JOIN series r ON i.series_uid = r.series_uid WHERE r.study_uid = s.study_uid),
        (SELECT COALESCE(SUM(i.bytes), 0) FROM instances i JOIN series r ON i.series_uid = r.series_uid
           WHERE r.study_uid = s.study_uid),
        (SELECT COALESCE(MAX(r.last_arrival), 0) FROM series r WHERE r.study_uid = s.study_uid),
        (SELECT GROUP_CONCAT(DISTINCT r.modality) FROM series r WHERE r.study_uid = s.study_uid)
        FROM studies s)");
    while (q.step()) {
      StudyInfo s;
      s.study_uid = q.text(0);
      s.study_date = q.text(1);
      s.study_time = q.text(2);
      s.description = q.text(3);
      s.accession = q.text(4);
      if (cfg_.read_patient_identity) s.patient_name = q.text(5), s.patient_id = q.text(6);
      s.last_viewed = q.real(7);
      s.open = pid_alive(q.integer(8));
      s.series_count = int(q.integer(9));
      s.instance_count = int(q.integer(10));
      s.bytes = std::uint64_t(q.integer(11));
      s.last_arrival = q.real(12);
      std::set<std::string> mods;
      std::string m = q.text(13), part;
      for (char ch : m + ",") {
        if (ch == ',') {
          if (!part.empty()) mods.insert(part);
          part.clear();
        } else {
          part += ch;
        }
      }
      s.modalities.assign(mods.begin(), mods.end());
      if (s.series_count > 0) out.push_back(std::move(s));
    }
    std::sort(out.begin(), out.end(), [](const StudyInfo& a, const StudyInfo& b) { return a.last_arrival > b.last_arrival; });
    return out;
  }

  std::vector<SeriesInfo> series(const std::string& study_uid) override {
    std::lock_guard<std::mutex> lock(mu_);
    update_states_locked();
    return series_where("r.study_uid = ?1", study_uid);
  }

  std::optional<SeriesInfo> series_by_uid(const std::string& uid) override {
    std::lock_guard<std::mutex> lock(mu_);
    update_states_locked();
    auto v = series_where("r.series_uid = ?1", uid);
    if (v.empty()) return std::nullopt;
    return v.front();
  }

  std::optional<StudyInfo> study_by_uid(const std::string& uid) override {
    for (StudyInfo& s : studies())
      if (s.study_uid == uid) return s;
    return std::nullopt;
  }

  Volume load_series(const std::string& uid, const LoadOptions& options,
                     const std::function<void(double)>& progress) override {
    auto s = series_by_uid(uid);
    if (!s) throw InputError("store " + cfg_.root + ": no series " + uid);
    if (progress) progress(0.0);
    Volume v;
    const std::string cache = cache_path(uid);
    // The parse from arrival serves the default mapping; other mappings and the patient identity (never cached)
    // come from the files.
    const bool plain = options.mapping == "auto" && !options.read_patient_identity;
    if (plain && s->state == SeriesState::Ready && cache_is_current(*s, cache)) {
      try {
        v = read_volume_cache(cache, progress);
        check_grid_size(v.dims.x, v.dims.y, v.dims.z, options.max_bytes, s->folder);
        v.series_uid = uid;
        v.source = s->folder;
      } catch (const InputError& e) {
        spdlog::warn("{}; reading the series from its files", e.what());
        v = Volume();
      }
    }
    if (v.voxels.empty()) {
      LoadOptions o = options;
      o.series_uid = uid;
      if (progress) o.progress = progress;
      v = load_volume(s->folder, o);
    }
    if (progress) progress(1.0);
    return v;
  }

  void mark_viewed(const std::string& study_uid) override {
    std::lock_guard<std::mutex> lock(mu_);
    Stmt(*sql_, "UPDATE studies SET last_viewed = ?1 WHERE study_uid = ?2").bind(1, now_s()).bind(2, study_uid).run();
  }

  void set_open(const std::string& study_uid) override {
    std::lock_guard<std::mutex> lock(mu_);
    const long long pid = ::getpid();
    Stmt(*sql_, "UPDATE studies SET open_pid = 0 WHERE open_pid = ?1").bind(1, pid).run();
    if (!study_uid.empty())
      Stmt(*sql_, "UPDATE studies SET open_pid = ?1 WHERE study_uid = ?2").bind(1, pid).bind(2, study_uid).run();
  }

  AddResult add_instance(const InstanceMeta& meta, const std::string& bytes) override {
    return add(meta, bytes.data(), bytes.size());
  }

  AddResult add_file(const InstanceMeta& meta, const std::string& path) override {
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec) return AddResult::Invalid;
    std::string bytes;
    bytes.resize(size);
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return AddResult::Invalid;
    const std::size_t got = std::fread(&bytes[0], 1, size, f);
    std::fclose(f);
    if (got != size) return AddResult::Invalid;
    return add(meta, bytes.data(), bytes.size());
  }

  bool mark_ready(const std::string& uid) override {
    std::vector<SeriesInfo> became;
    {
      std::lock_guard<std::mutex> lock(mu_);
      Stmt q(*sql_, "UPDATE series SET state = 'ready' WHERE series_uid = ?1 AND state != 'ready'");
      q.bind(1, uid).run();
      const bool changed = sqlite3_changes(sql_->db()) > 0;
      auto v = series_where("r.series_uid = ?1", uid);
      if (v.empty()) return false;
      if (changed) became.push_back(v.front());
    }
    notify(became);
    return true;
  }

  std::vector<std::string> update_states() override {
    std::vector<SeriesInfo> became;
    {
      std::lock_guard<std::mutex> lock(mu_);
      became = update_states_locked();
    }
    notify(became);
    std::vector<std::string> uids;
    for (const SeriesInfo& s : became) uids.push_back(s.series_uid);
    return uids;
  }

  void on_ready(std::function<void(const SeriesInfo&)> callback) override {
    std::lock_guard<std::mutex> lock(mu_);
    on_ready_ = std::move(callback);
  }

  int rebuild_index() override {
    std::lock_guard<std::mutex> lock(mu_);
    return rebuild_locked();
  }

  bool remove_study(const std::string& study_uid) override {
    std::lock_guard<std::mutex> lock(mu_);
    return remove_study_locked(study_uid, true);
  }

  std::uint64_t total_bytes() override {
    std::lock_guard<std::mutex> lock(mu_);
    return total_bytes_locked();
  }

  const StoreConfig& config() const override { return cfg_; }

 private:
  void prepare_folder() {
    if (cfg_.root.empty()) throw InputError("study store: no folder given");
    std::error_code ec;
    fs::create_directories(cfg_.root, ec);
    if (ec) throw InputError(cfg_.root + ": cannot create the study store folder (" + ec.message() + ")");
    // Only the kiosk's user may read the studies (patient data).
    if (::chmod(cfg_.root.c_str(), 0700) != 0)
      throw InputError(cfg_.root + ": cannot make the study store folder private (" + std::strerror(errno) + ")");
    struct stat st {};
    if (::stat(cfg_.root.c_str(), &st) != 0 || (st.st_mode & 077) != 0)
      throw InputError(cfg_.root + ": the study store folder is readable by other users");
    for (const char* sub : {"studies", "incoming", "cache"}) {
      fs::create_directories(cfg_.root + "/" + sub, ec);
      if (ec) throw InputError(cfg_.root + "/" + sub + ": cannot create (" + ec.message() + ")");
      ::chmod((cfg_.root + "/" + sub).c_str(), 0700);
    }
    // Whatever an interrupted transfer left half-written.
    int removed = 0;
    for (fs::directory_iterator it(cfg_.root + "/incoming", ec), end; !ec && it != end; it.increment(ec)) {
      fs::remove(it->path(), ec);
      ++removed;
    }
    if (removed) spdlog::info("store {}: removed {} partial file(s) of interrupted transfers", cfg_.root, removed);
  }

  void open_index(const std::string& path) {
    sql_ = std::make_unique<Sql>(path);
    sql_->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;");
    sql_->exec(kSchema);
    Stmt(*sql_, "SELECT COUNT(*) FROM instances").step();  // an unreadable file fails here
    ::chmod(path.c_str(), 0600);
  }

  std::string series_dir(const std::string& study, const std::string& series) const {
    return cfg_.root + "/studies/" + study + "/" + series;
  }
  std::string cache_path(const std::string& series) const { return cfg_.root + "/cache/" + series + ".vol"; }
  bool cache_is_current(const SeriesInfo& s, const std::string& cache) const {
    struct stat st {};
    if (::stat(cache.c_str(), &st) != 0) return false;
    return double(st.st_mtim.tv_sec) + 1e-9 * double(st.st_mtim.tv_nsec) >= s.last_arrival;
  }

  std::vector<SeriesInfo> series_where(const char* where, const std::string& arg) {
    std::vector<SeriesInfo> out;
    std::string sql = R"(SELECT r.series_uid, r.study_uid, r.modality, r.description, r.body_part, r.series_number,
        r.state, r.last_arrival, COUNT(i.sop_uid), COALESCE(SUM(i.frames), 0), COALESCE(SUM(i.bytes), 0)
        FROM series r LEFT JOIN instances i ON i.series_uid = r.series_uid WHERE )" +
                      std::string(where) + " GROUP BY r.series_uid ORDER BY r.series_number, r.last_arrival";
    Stmt q(*sql_, sql.c_str());
    q.bind(1, arg);
    while (q.step()) {
      SeriesInfo s;
      s.series_uid = q.text(0);
      s.study_uid = q.text(1);
      s.modality = q.text(2);
      s.description = q.text(3);
      s.body_part = q.text(4);
      s.series_number = int(q.integer(5));
      s.state = q.text(6) == "ready" ? SeriesState::Ready : SeriesState::Receiving;
      s.last_arrival = q.real(7);
      s.instance_count = int(q.integer(8));
      s.frame_count = int(q.integer(9));
      s.bytes = std::uint64_t(q.integer(10));
      s.folder = series_dir(s.study_uid, s.series_uid);
      if (s.instance_count > 0) out.push_back(std::move(s));
    }
    return out;
  }

  std::vector<SeriesInfo> update_states_locked() {
    std::vector<std::string> uids;
    {
      Stmt q(*sql_, "SELECT series_uid FROM series WHERE state = 'receiving' AND last_arrival <= ?1");
      q.bind(1, now_s() - cfg_.settle_s);
      while (q.step()) uids.push_back(q.text(0));
    }
    std::vector<SeriesInfo> became;
    for (const std::string& uid : uids) {
      Stmt(*sql_, "UPDATE series SET state = 'ready' WHERE series_uid = ?1").bind(1, uid).run();
      auto v = series_where("r.series_uid = ?1", uid);
      if (!v.empty()) became.push_back(v.front());
    }
    return became;
  }

  void notify(const std::vector<SeriesInfo>& became) {
    std::function<void(const SeriesInfo&)> cb;
    {
      std::lock_guard<std::mutex> lock(mu_);
      cb = on_ready_;
    }
    for (const SeriesInfo& s : became) {
      spdlog::info("store: series {} ready ({} instances)", s.series_uid, s.instance_count);
      if (cb) cb(s);
    }
  }

  std::uint64_t total_bytes_locked() {
    Stmt q(*sql_, "SELECT COALESCE(SUM(bytes), 0) FROM instances");
    q.step();
    return std::uint64_t(q.integer(0));
  }

  bool remove_study_locked(const std::string& study_uid, bool refuse_open) {
    long long pid = 0;
    {
      Stmt q(*sql_, "SELECT open_pid FROM studies WHERE study_uid = ?1");
      q.bind(1, study_uid);
      if (!q.step()) return false;
      pid = q.integer(0);
    }
    if (refuse_open && pid_alive(pid)) return false;
    std::vector<std::string> series;
    {
      Stmt q(*sql_, "SELECT series_uid FROM series WHERE study_uid = ?1");
      q.bind(1, study_uid);
      while (q.step()) series.push_back(q.text(0));
    }
    // Index first (an index row without a file would be a lie; a file without a row is re-indexed at open).
    sql_->exec("BEGIN IMMEDIATE");
    try {
      for (const std::string& s : series) {
        Stmt(*sql_, "DELETE FROM instances WHERE series_uid = ?1").bind(1, s).run();
        Stmt(*sql_, "DELETE FROM series WHERE series_uid = ?1").bind(1, s).run();
      }
      Stmt(*sql_, "DELETE FROM studies WHERE study_uid = ?1").bind(1, study_uid).run();
      sql_->exec("COMMIT");
    } catch (...) {
      sql_->exec("ROLLBACK");
      throw;
    }
    std::error_code ec;
    for (const std::string& s : series) fs::remove(cache_path(s), ec);
    fs::remove_all(cfg_.root + "/studies/" + study_uid, ec);
    return true;
  }

  // Frees room for `need` more bytes under the quota and the free-space floor by deleting the least recently
  // used studies (viewed, else arrived), never an open one nor `keep` (the one receiving).
  bool make_room_locked(std::uint64_t need, const std::string& keep) {
    for (;;) {
      const std::uint64_t total = total_bytes_locked();
      bool over_quota = cfg_.quota_bytes > 0 && total + need > cfg_.quota_bytes;
      struct statvfs vfs {};
      bool low_disk = false;
      if (cfg_.keep_free_bytes > 0 && ::statvfs(cfg_.root.c_str(), &vfs) == 0) {
        const std::uint64_t free_bytes = std::uint64_t(vfs.f_bavail) * vfs.f_frsize;
        low_disk = free_bytes < need + cfg_.keep_free_bytes;
      }
      if (!over_quota && !low_disk) return true;
      std::string victim;
      {
        // Recency of use: the last view, or the arrival for a study never viewed (a study that just came in is
        // likely the next one read, so it is not the first to go).
        Stmt q(*sql_, R"(SELECT s.study_uid, s.open_pid FROM studies s ORDER BY MAX(s.last_viewed,
            (SELECT COALESCE(MAX(r.last_arrival), 0) FROM series r WHERE r.study_uid = s.study_uid)))");
        while (q.step()) {
          const std::string uid = q.text(0);
          if (uid == keep || pid_alive(q.integer(1))) continue;
          victim = uid;
          break;
        }
      }
      if (victim.empty()) return false;
      spdlog::warn("store {}: {} purging the least recently viewed study {} to make room", cfg_.root,
                   over_quota ? "quota reached:" : "disk nearly full:", victim);
      remove_study_locked(victim, true);
    }
  }

  AddResult add(const InstanceMeta& m, const char* bytes, std::size_t n) {
    if (!valid_uid(m.sop_instance_uid) || !valid_uid(m.series_uid) || !valid_uid(m.study_uid))
      return AddResult::Invalid;
    std::lock_guard<std::mutex> lock(mu_);
    {
      Stmt q(*sql_, "SELECT file FROM instances WHERE sop_uid = ?1");
      q.bind(1, m.sop_instance_uid);
      if (q.step()) {
        std::error_code ec;
        if (fs::exists(cfg_.root + "/" + q.text(0), ec)) return AddResult::Duplicate;
      }
    }
    if (!make_room_locked(n, m.study_uid)) {
      spdlog::error("store {}: no room for an instance of {} bytes (quota {} MiB, keep free {} MiB): refused",
                    cfg_.root, n, cfg_.quota_bytes >> 20, cfg_.keep_free_bytes >> 20);
      return AddResult::OutOfResources;
    }
    static thread_local std::mt19937_64 rng(std::random_device{}());
    const std::string tmp = cfg_.root + "/incoming/" + std::to_string(rng()) + ".part";
    if (!write_file_synced(tmp, bytes, n)) {
      spdlog::error("store {}: writing an instance failed ({}): refused", cfg_.root, std::strerror(errno));
      return AddResult::OutOfResources;  // ENOSPC, EDQUOT or an I/O error: the sender may retry later
    }
    const std::string dir = series_dir(m.study_uid, m.series_uid);
    const std::string rel = "studies/" + m.study_uid + "/" + m.series_uid + "/" + m.sop_instance_uid + ".dcm";
    try {
      const bool new_study = !fs::exists(cfg_.root + "/studies/" + m.study_uid);
      const bool new_series = !fs::exists(dir);
      fs::create_directories(dir);
      if (std::rename(tmp.c_str(), (cfg_.root + "/" + rel).c_str()) != 0)
        throw std::system_error(errno, std::generic_category(), "rename");
      fsync_path(dir, true);
      if (new_series) fsync_path(cfg_.root + "/studies/" + m.study_uid, true);
      if (new_study) fsync_path(cfg_.root + "/studies", true);
      // incoming/ itself is not fsynced: if its entry's removal were lost, a stale name there is removed at open.
    } catch (const std::exception& e) {
      std::error_code ec;
      fs::remove(tmp, ec);
      fs::remove(cfg_.root + "/" + rel, ec);
      spdlog::error("store {}: placing an instance failed ({}): refused", cfg_.root, e.what());
      return AddResult::OutOfResources;
    }
    try {
      index_locked(m, rel, n, now_s());
    } catch (const std::exception& e) {
      std::error_code ec;
      fs::remove(cfg_.root + "/" + rel, ec);
      spdlog::error("store {}: indexing an instance failed ({}): refused", cfg_.root, e.what());
      return AddResult::OutOfResources;
    }
    return AddResult::Stored;
  }

  void index_locked(const InstanceMeta& m, const std::string& rel, std::uint64_t bytes, double arrived) {
    sql_->exec("BEGIN IMMEDIATE");
    try {
      Stmt(*sql_, R"(INSERT INTO studies(study_uid, patient_name, patient_id, study_date, study_time, description,
          accession) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7) ON CONFLICT(study_uid) DO NOTHING)")
          .bind(1, m.study_uid).bind(2, m.patient_name).bind(3, m.patient_id).bind(4, m.study_date)
          .bind(5, m.study_time).bind(6, m.study_description).bind(7, m.accession).run();
      Stmt(*sql_, R"(INSERT INTO series(series_uid, study_uid, modality, description, body_part, series_number, state,
          last_arrival) VALUES(?1, ?2, ?3, ?4, ?5, ?6, 'receiving', ?7)
          ON CONFLICT(series_uid) DO UPDATE SET state = 'receiving', last_arrival = MAX(last_arrival, ?7))")
          .bind(1, m.series_uid).bind(2, m.study_uid).bind(3, m.modality).bind(4, m.series_description)
          .bind(5, m.body_part).bind(6, m.series_number).bind(7, arrived).run();
      Stmt(*sql_, R"(INSERT OR REPLACE INTO instances(sop_uid, series_uid, file, bytes, frames, arrived)
          VALUES(?1, ?2, ?3, ?4, ?5, ?6))")
          .bind(1, m.sop_instance_uid).bind(2, m.series_uid).bind(3, rel).bind(4, (long long)bytes)
          .bind(5, m.frames).bind(6, arrived).run();
      sql_->exec("COMMIT");
    } catch (...) {
      sqlite3_exec(sql_->db(), "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  // Every *.dcm under studies/ (a file not indexed is indexed; a row whose file is gone is dropped).
  std::vector<std::string> files_on_disk() {
    std::vector<std::string> out;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(cfg_.root + "/studies", ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec) && it->path().extension() == ".dcm")
        out.push_back(fs::relative(it->path(), cfg_.root, ec).string());
    return out;
  }

  int index_files_locked(const std::vector<std::string>& rels, bool ready) {
    int n = 0;
    for (const std::string& rel : rels) {
      try {
        const std::string path = cfg_.root + "/" + rel;
        InstanceMeta m = meta_from_file(path);
        // The file's place must match its UIDs (a misplaced file would be shown in the wrong series).
        const std::string want = "studies/" + m.study_uid + "/" + m.series_uid + "/" + m.sop_instance_uid + ".dcm";
        if (rel != want) {
          spdlog::warn("store {}: {} does not match its UIDs; not indexed", cfg_.root, rel);
          continue;
        }
        struct stat st {};
        ::stat(path.c_str(), &st);
        index_locked(m, rel, std::uint64_t(st.st_size), double(st.st_mtime));
        ++n;
      } catch (const std::exception& e) {
        spdlog::warn("store {}: {} not indexed: {}", cfg_.root, rel, e.what());
      }
    }
    if (ready) sql_->exec("UPDATE series SET state = 'ready'");
    return n;
  }

  int rebuild_locked() {
    sql_->exec("DELETE FROM instances; DELETE FROM series; DELETE FROM studies;");
    const int n = index_files_locked(files_on_disk(), false);
    spdlog::info("store {}: index rebuilt from the files: {} instance(s)", cfg_.root, n);
    return n;
  }

  void reconcile_locked() {
    std::set<std::string> indexed;
    {
      Stmt q(*sql_, "SELECT file FROM instances");
      while (q.step()) indexed.insert(q.text(0));
    }
    std::vector<std::string> missing;
    std::set<std::string> on_disk;
    for (const std::string& rel : files_on_disk()) {
      on_disk.insert(rel);
      if (!indexed.count(rel)) missing.push_back(rel);
    }
    int dropped = 0;
    for (const std::string& rel : indexed)
      if (!on_disk.count(rel)) {
        Stmt(*sql_, "DELETE FROM instances WHERE file = ?1").bind(1, rel).run();
        ++dropped;
      }
    if (dropped) {
      sql_->exec("DELETE FROM series WHERE series_uid NOT IN (SELECT series_uid FROM instances)");
      sql_->exec("DELETE FROM studies WHERE study_uid NOT IN (SELECT study_uid FROM series)");
    }
    if (!missing.empty() || dropped)
      spdlog::info("store {}: {} file(s) indexed, {} row(s) without a file dropped", cfg_.root,
                   index_files_locked(missing, false), dropped);
  }

  StoreConfig cfg_;
  std::mutex mu_;
  std::unique_ptr<Sql> sql_;
  std::function<void(const SeriesInfo&)> on_ready_;
};

}  // namespace

std::unique_ptr<StudyStore> StudyStore::open(const StoreConfig& config) {
  return std::make_unique<SqliteStudyStore>(config);
}

}  // namespace fdvr::store
