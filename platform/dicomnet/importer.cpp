#include "platform/dicomnet/importer.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcdicdir.h>
#include <dcmtk/dcmdata/dcdirrec.h>

#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <spdlog/spdlog.h>

#include "platform/error.h"
#include "platform/store/instance_header.h"

namespace fdvr::dicomnet {
namespace {

namespace fs = std::filesystem;

void add_one(store::StudyStore& store, const std::string& file, ImportReport& r) {
  store::InstanceMeta m;
  try {
    m = store::meta_from_file(file);
  } catch (const std::exception& e) {
    ++r.skipped;
    r.messages.push_back(fs::path(file).filename().string() + ": not DICOM");
    return;
  }
  switch (store.add_file(m, file)) {
    case store::AddResult::Stored:
      ++r.stored;
      if (std::find(r.series.begin(), r.series.end(), m.series_uid) == r.series.end()) r.series.push_back(m.series_uid);
      break;
    case store::AddResult::Duplicate: ++r.duplicates; break;
    case store::AddResult::OutOfResources:
      ++r.refused;
      r.messages.push_back(fs::path(file).filename().string() + ": no room in the store");
      break;
    case store::AddResult::Invalid:
      ++r.skipped;
      r.messages.push_back(fs::path(file).filename().string() + ": no valid Study/Series/SOP Instance UIDs");
      break;
  }
}

// A DICOMDIR's ReferencedFileID ("DIR1\\IMG0001") as a path under its folder. Discs are often mounted with the
// names in lower case, so a component that is not found as written is looked up case-insensitively.
std::string resolve_file_id(const fs::path& base, const std::string& id) {
  fs::path p = base;
  std::string part;
  auto step = [&](const std::string& name) {
    std::error_code ec;
    if (fs::exists(p / name, ec)) return p / name;
    for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
      std::string a = it->path().filename().string(), b = name;
      std::transform(a.begin(), a.end(), a.begin(), ::tolower);
      std::transform(b.begin(), b.end(), b.begin(), ::tolower);
      if (a == b) return it->path();
    }
    return p / name;
  };
  for (char c : id + "\\") {
    if (c == '\\') {
      if (part == ".." || part == ".") return {};  // a record must not point outside the medium
      if (!part.empty()) p = step(part);
      part.clear();
    } else {
      part += c;
    }
  }
  return p.string();
}

void walk_records(DcmDirectoryRecord& rec, const fs::path& base, std::vector<std::string>& files) {
  for (unsigned long i = 0; i < rec.cardSub(); ++i) {
    DcmDirectoryRecord* sub = rec.getSub(i);
    if (!sub) continue;
    const E_DirRecType t = sub->getRecordType();
    if (t == ERT_Image || t == ERT_Private) {  // image records (and private ones naming a file, e.g. multi-frame)
      OFString id;
      if (sub->findAndGetOFStringArray(DCM_ReferencedFileID, id).good() && !id.empty()) {
        const std::string f = resolve_file_id(base, id.c_str());
        if (!f.empty()) files.push_back(f);
      }
    }
    walk_records(*sub, base, files);
  }
}

}  // namespace

ImportReport& ImportReport::operator+=(const ImportReport& o) {
  stored += o.stored;
  duplicates += o.duplicates;
  refused += o.refused;
  skipped += o.skipped;
  for (const auto& s : o.series)
    if (std::find(series.begin(), series.end(), s) == series.end()) series.push_back(s);
  messages.insert(messages.end(), o.messages.begin(), o.messages.end());
  return *this;
}

ImportReport import_dicomdir(store::StudyStore& store, const std::string& file) {
  DcmDicomDir dir(file.c_str());
  if (dir.error().bad()) throw InputError(file + ": not a readable DICOMDIR (" + std::string(dir.error().text()) + ")");
  std::vector<std::string> files;
  walk_records(dir.getRootRecord(), fs::path(file).parent_path(), files);
  if (files.empty()) throw InputError(file + ": the DICOMDIR names no image files");
  ImportReport r;
  for (const std::string& f : files) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) {
      ++r.skipped;
      r.messages.push_back(fs::path(f).filename().string() + ": named by the DICOMDIR but missing");
      continue;
    }
    add_one(store, f, r);
  }
  spdlog::info("import {}: DICOMDIR with {} image record(s): {} stored, {} already there, {} refused, {} skipped", file,
               files.size(), r.stored, r.duplicates, r.refused, r.skipped);
  return r;
}

ImportReport import_path(store::StudyStore& store, const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
  if (fs::is_directory(path, ec)) {
    for (const char* name : {"DICOMDIR", "dicomdir"})
      if (fs::is_regular_file(fs::path(path) / name, ec)) return import_dicomdir(store, (fs::path(path) / name).string());
    ImportReport r;
    std::vector<std::string> files;
    for (fs::recursive_directory_iterator it(path, fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec)) files.push_back(it->path().string());
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) add_one(store, f, r);
    spdlog::info("import {}: {} file(s): {} stored, {} already there, {} refused, {} skipped", path, files.size(),
                 r.stored, r.duplicates, r.refused, r.skipped);
    return r;
  }
  const std::string name = fs::path(path).filename().string();
  if (name == "DICOMDIR" || name == "dicomdir") return import_dicomdir(store, path);
  ImportReport r;
  add_one(store, path, r);
  return r;
}

FolderWatcher::FolderWatcher(store::StudyStore& store, std::string folder) : store_(store), folder_(std::move(folder)) {}
FolderWatcher::~FolderWatcher() { stop(); }

void FolderWatcher::start() {
  if (fd_ >= 0) return;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  fd_ = inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
  if (fd_ < 0) throw InputError(folder_ + ": cannot watch (inotify: " + std::strerror(errno) + ")");
  wd_ = inotify_add_watch(fd_, folder_.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO);
  if (wd_ < 0 || ::pipe(wake_) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw InputError(folder_ + ": cannot watch (" + why + ")");
  }
  // What was dropped while nobody watched.
  for (fs::directory_iterator it(folder_, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) take(it->path().string());
  thread_ = std::thread([this] { run(); });
  spdlog::info("import: watching {}", folder_);
}

void FolderWatcher::stop() {
  if (fd_ < 0) return;
  const char x = 'x';
  (void)!::write(wake_[1], &x, 1);
  if (thread_.joinable()) thread_.join();
  ::close(fd_);
  ::close(wake_[0]);
  ::close(wake_[1]);
  fd_ = -1;
}

void FolderWatcher::take(const std::string& file) {
  const std::string name = fs::path(file).filename().string();
  if (name.empty() || name[0] == '.') return;  // hidden names: a copier's temporary file, renamed when complete
  ImportReport r;
  add_one(store_, file, r);
  if (r.stored || r.duplicates) {
    imported_ += r.stored;
    std::error_code ec;
    fs::remove(file, ec);  // it is in the store now
  } else {
    for (const std::string& m : r.messages) spdlog::warn("import {}: {}", folder_, m);
  }
}

void FolderWatcher::run() {
  alignas(struct inotify_event) char buf[8192];
  for (;;) {
    pollfd p[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    if (::poll(p, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (p[1].revents) return;
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) continue;
    for (char* at = buf; at < buf + n;) {
      auto* e = reinterpret_cast<struct inotify_event*>(at);
      if (e->len > 0) take(folder_ + "/" + e->name);
      at += sizeof(struct inotify_event) + e->len;
    }
  }
}

}  // namespace fdvr::dicomnet
