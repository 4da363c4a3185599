// What the study browser lists and opens: the studies and series the kiosk has received. The browser talks to
// this small interface only; store_catalog.cpp adapts the study store (platform/store) to it, and tests can
// give it any list. Patient identity is in it only when the kiosk's privacy.show_patient allows.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kernels/volume.h"

namespace fdvr {

struct CatalogSeries {
  std::string uid, study_uid;
  std::string modality, description, body_part;
  int number = 0;
  int slices = 0;            // slices (frames) stored so far
  bool ready = false;        // false: still receiving
};

struct CatalogStudy {
  std::string uid;
  std::string date;          // YYYYMMDD (may be empty)
  std::string description;
  std::string patient;       // "name, ID" only where privacy.show_patient allows; else empty
  std::vector<CatalogSeries> series;
};

// Who a load is for: the viewer's open (the reader waits for it) or a list thumbnail (in the background).
enum class LoadPurpose { Open, Thumbnail };

class StudyCatalog {
 public:
  virtual ~StudyCatalog() = default;
  // Studies, the most recent first, each with its series (any thread).
  virtual std::vector<CatalogStudy> studies() = 0;
  // Loads one series as a volume (InputError when it does not load); any thread. `progress` (may be empty)
  // gets the fraction done, on the loading thread. An open never waits for a thumbnail's load.
  virtual Volume load(const std::string& series_uid, const std::function<void(double)>& progress = {},
                      LoadPurpose purpose = LoadPurpose::Open) = 0;
  // The series shown now (never purged while shown; last-viewed bookkeeping).
  virtual void opened(const CatalogSeries& series) { (void)series; }
  virtual std::string describe() const = 0;  // for the log: "study store /var/lib/focusdvr/store"
};

struct StoreCatalogOptions {
  std::string root;
  double settle_s = 10;
  bool show_patient = false;
};
// The study store as a catalog. InputError when the store cannot be opened, or when this build has no store.
std::unique_ptr<StudyCatalog> open_store_catalog(const StoreCatalogOptions& options);

}  // namespace fdvr
