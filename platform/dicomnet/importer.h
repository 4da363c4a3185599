// Studies from removable media and folders into the study store: a DICOMDIR (read through its directory records:
// patient -> study -> series -> image, each image record naming its file; not a blind walk of the disc), plain folder
// trees with subfolders, single files, and a watched drop folder (inotify: a file is imported once written and
// closed, or moved in, and then removed from the drop folder).
#pragma once

#include <atomic>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "platform/store/study_store.h"

namespace fdvr::dicomnet {

struct ImportReport {
  int stored = 0, duplicates = 0, refused = 0, skipped = 0;  // skipped: not DICOM, or not an image a record names
  std::vector<std::string> series;  // series that received instances (the caller may mark them ready)
  std::vector<std::string> messages;  // why files were skipped or refused (file names, never patient data)
  ImportReport& operator+=(const ImportReport& o);
};

// A DICOMDIR file (or a folder holding one at its top: then only its records are read), a folder tree, or a file.
// Throws InputError for a path that does not exist or a DICOMDIR DCMTK cannot read.
ImportReport import_path(store::StudyStore& store, const std::string& path);
ImportReport import_dicomdir(store::StudyStore& store, const std::string& dicomdir_file);

class FolderWatcher {
 public:
  FolderWatcher(store::StudyStore& store, std::string folder);
  ~FolderWatcher();
  void start();  // imports what is already there, then watches; InputError when the folder cannot be watched
  void stop();
  int imported() const { return imported_; }

 private:
  void run();
  void take(const std::string& file);
  store::StudyStore& store_;
  std::string folder_;
  int fd_ = -1, wd_ = -1, wake_[2] = {-1, -1};
  std::thread thread_;
  std::atomic<int> imported_{0};
};

}  // namespace fdvr::dicomnet
