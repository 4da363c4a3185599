// The study store: the DICOM instances a kiosk received (C-STORE, C-MOVE, C-GET) or imported (watched folder,
// DICOMDIR, folder trees), kept as files in one folder per series, with an index in SQLite (WAL) that can be
// rebuilt from the files. See platform/store/README.md for the layout and the guarantees.
//
// Two sides use it:
//  - the intake (platform/dicomnet's storage SCP, the importers) calls add_instance() for each instance;
//  - the readers (the kiosk's study browser, focusdvr-dicom list) call the read API below.
// Several processes may open the same store at once (SQLite WAL); every call is safe from any thread.
//
// The read API (StudyInfo, SeriesInfo, studies(), series(), series_by_uid(), load_series(), mark_viewed(),
// set_open()) is stable: new fields may be added to the structs, none is removed or renamed.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kernels/volume.h"
#include "platform/io/volume_io.h"

namespace fdvr::store {

// A series is Receiving while instances still arrive, Ready once none came for StoreConfig::settle_s seconds
// or when mark_ready() was called. A Receiving series may be shown (with its count) but should not be opened.
enum class SeriesState { Receiving, Ready };
const char* state_name(SeriesState s);  // "receiving" | "ready"

struct SeriesInfo {
  std::string series_uid;    // SeriesInstanceUID
  std::string study_uid;     // StudyInstanceUID of its study
  std::string modality;      // CT, MR, ... (may be empty)
  std::string description;   // SeriesDescription (may be empty)
  std::string body_part;     // BodyPartExamined (may be empty)
  int series_number = 0;     // SeriesNumber (0 when absent)
  int instance_count = 0;    // instances stored (a multi-frame object counts once)
  int frame_count = 0;       // slices: sum of NumberOfFrames (1 per classic instance)
  SeriesState state = SeriesState::Receiving;
  double last_arrival = 0;   // Unix time of the last stored instance
  std::string folder;        // the series' folder: every file in it belongs to this series
  std::uint64_t bytes = 0;   // on disk
};

struct StudyInfo {
  std::string study_uid;     // StudyInstanceUID
  std::string study_date;    // StudyDate as YYYYMMDD (may be empty)
  std::string study_time;    // StudyTime as HHMMSS[.frac] (may be empty)
  std::string description;   // StudyDescription (may be empty)
  std::string accession;     // AccessionNumber (may be empty)
  std::vector<std::string> modalities;  // of its series, sorted, unique
  int series_count = 0;
  int instance_count = 0;
  // PatientName and PatientID: filled only when the store was opened with read_patient_identity (the kiosk's
  // privacy.show_patient); empty otherwise. Never log them.
  std::string patient_name, patient_id;
  double last_viewed = 0;    // Unix time of the last mark_viewed(); 0 = never viewed
  double last_arrival = 0;   // Unix time of the last stored instance of any of its series
  bool open = false;         // a live process holds it open (set_open): quota purging skips it
  std::uint64_t bytes = 0;
};

struct StoreConfig {
  std::string root;                 // the store folder (created mode 0700; refused when others can read it)
  double settle_s = 10;             // a series is ready this long after its last instance
  std::uint64_t quota_bytes = 0;    // 0 = no quota (only the disk's free space limits it)
  std::uint64_t keep_free_bytes = 64ull << 20;  // refuse an instance that would leave less free on the disk
  bool read_patient_identity = false;  // fill StudyInfo::patient_name/patient_id (privacy.show_patient)
};

// What the intake knows about one instance (read from its header); the store keeps it in the index.
struct InstanceMeta {
  std::string sop_instance_uid, sop_class_uid, transfer_syntax;
  std::string study_uid, series_uid;
  std::string patient_name, patient_id;  // kept only in the index (in the 0700 folder), never logged
  std::string study_date, study_time, study_description, accession;
  std::string modality, series_description, body_part;
  int series_number = 0;
  int frames = 1;
};

// Outcome of add_instance, mapped by the SCP to DIMSE statuses.
enum class AddResult {
  Stored,          // written, fsynced, indexed: answer success
  Duplicate,       // that SOP Instance UID is already stored: nothing written, answer success
  OutOfResources,  // disk full, quota exceeded with nothing purgeable, or a write error: answer A700
  Invalid,         // missing UIDs or a UID that is not a valid UID: answer A900/C000 (cannot understand)
};

class StudyStore {
 public:
  // Opens (creating when needed) the store at config.root: makes the folder 0700, opens the index (rebuilding it
  // from the files when it is missing or unreadable), removes partial files left by an interrupted transfer.
  // Throws InputError naming the folder when it cannot be used.
  static std::unique_ptr<StudyStore> open(const StoreConfig& config);
  virtual ~StudyStore() = default;

  // ---- read API (the study browser builds on this) ----
  // Studies, the most recent arrival first. Series states are brought up to date (settle time) first.
  virtual std::vector<StudyInfo> studies() = 0;
  // Series of one study, by SeriesNumber then arrival. Empty for an unknown study.
  virtual std::vector<SeriesInfo> series(const std::string& study_uid) = 0;
  virtual std::optional<SeriesInfo> series_by_uid(const std::string& series_uid) = 0;
  virtual std::optional<StudyInfo> study_by_uid(const std::string& study_uid) = 0;
  // The loader hook: loads the series as a Volume (the cached parse from its arrival when there is one, else
  // its folder through the DICOM loader with options.series_uid set). Throws InputError for an unknown series
  // or one that does not load; a Receiving series is loaded too, as it is (the caller decides).
  // progress (may be empty) is called with a fraction in [0, 1] while it loads.
  virtual Volume load_series(const std::string& series_uid, const LoadOptions& options,
                             const std::function<void(double)>& progress = {}) = 0;
  // Last-viewed bookkeeping: the quota purges the least recently viewed studies first.
  virtual void mark_viewed(const std::string& study_uid) = 0;
  // The study this process shows now (empty: none). It is never purged while this process lives.
  virtual void set_open(const std::string& study_uid) = 0;

  // ---- intake ----
  // Stores one instance whose encoded file bytes (a DICOM Part 10 file) are `file_bytes`. Returns only once the
  // file and its folder are fsynced and the index says so. Thread-safe; concurrent calls for one series are fine.
  virtual AddResult add_instance(const InstanceMeta& meta, const std::string& file_bytes) = 0;
  // Same, for a file already on this machine (import): copied into the store.
  virtual AddResult add_file(const InstanceMeta& meta, const std::string& path) = 0;
  // Marks a series ready now (e.g. the PACS's C-MOVE said it sent everything). False for an unknown series.
  virtual bool mark_ready(const std::string& series_uid) = 0;
  // Applies the settle time: series with no arrival for settle_s become Ready. Returns the series that became
  // ready in this call (the caller may then parse them once, see prepare_series).
  virtual std::vector<std::string> update_states() = 0;
  // Called for each series that becomes ready in update_states/mark_ready (e.g. to parse it once at arrival).
  virtual void on_ready(std::function<void(const SeriesInfo&)> callback) = 0;

  // ---- maintenance ----
  // Rebuilds the index from the files (the files are the truth). Returns the number of instances indexed.
  virtual int rebuild_index() = 0;
  // Deletes a study (files and index rows). False when it is open or unknown.
  virtual bool remove_study(const std::string& study_uid) = 0;
  virtual std::uint64_t total_bytes() = 0;
  virtual const StoreConfig& config() const = 0;
};

// Parses a ready series once (the DICOM loader: scan, decode, resample) and keeps the result as the series' cache,
// which load_series then reads instead of the slices. Meant for StudyStore::on_ready, i.e. at arrival. Logs and
// returns false when the series does not load (it is then loaded from its files at open, with the message).
bool parse_once(StudyStore& store, const SeriesInfo& series);

// The cache file behind parse_once (root/cache/<SeriesInstanceUID>.vol): written under a temporary name and renamed;
// read back with the same voxels, grid and units. read_volume_cache throws InputError for a missing or damaged file.
void write_volume_cache(const Volume& volume, const std::string& path);
Volume read_volume_cache(const std::string& path, const std::function<void(double)>& progress = {});

}  // namespace fdvr::store
