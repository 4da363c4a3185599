// The study store (platform/store) as the browser's catalog.
#include <mutex>

#include "browser_catalog.h"
#include "platform/store/study_store.h"

namespace fdvr {

namespace {

class StoreCatalog : public StudyCatalog {
 public:
  explicit StoreCatalog(const StoreCatalogOptions& o) : root_(o.root), show_patient_(o.show_patient) {
    store::StoreConfig c;
    c.root = o.root;
    c.settle_s = o.settle_s;
    c.read_patient_identity = o.show_patient;
    store_ = store::StudyStore::open(c);
    // Loads (seconds for a large series) go through handles of their own, so the list can be read meanwhile: one
    // handle serializes its calls, and the store is made for several handles at once (SQLite WAL). The viewer's
    // open and the thumbnails each have one, so an open never waits behind a thumbnail's (low-priority) load.
    loader_ = store::StudyStore::open(c);
    thumbnail_loader_ = store::StudyStore::open(c);
  }

  std::vector<CatalogStudy> studies() override {
    std::vector<CatalogStudy> out;
    for (const store::StudyInfo& st : store_->studies()) {
      CatalogStudy c;
      c.uid = st.study_uid;
      c.date = st.study_date;
      c.description = st.description;
      if (show_patient_ && !st.patient_name.empty()) c.patient = st.patient_name + (st.patient_id.empty() ? "" : ", " + st.patient_id);
      for (const store::SeriesInfo& se : store_->series(st.study_uid)) {
        CatalogSeries s;
        s.uid = se.series_uid;
        s.study_uid = se.study_uid;
        s.modality = se.modality;
        s.description = se.description;
        s.body_part = se.body_part;
        s.number = se.series_number;
        s.slices = se.frame_count;
        s.ready = se.state == store::SeriesState::Ready;
        c.series.push_back(s);
      }
      out.push_back(std::move(c));
    }
    return out;
  }

  Volume load(const std::string& series_uid, const std::function<void(double)>& progress,
              LoadPurpose purpose) override {
    LoadOptions o;
    o.series_uid = series_uid;
    // A thumbnail shows no patient identity, and without it the store serves the parse kept from arrival.
    o.read_patient_identity = show_patient_ && purpose == LoadPurpose::Open;
    const bool open = purpose == LoadPurpose::Open;
    std::lock_guard<std::mutex> lock(open ? open_mutex_ : thumbnail_mutex_);
    return (open ? loader_ : thumbnail_loader_)->load_series(series_uid, o, progress);
  }

  void opened(const CatalogSeries& s) override {
    store_->set_open(s.study_uid);
    store_->mark_viewed(s.study_uid);
  }

  std::string describe() const override { return "study store " + root_; }

 private:
  std::string root_;
  bool show_patient_;
  std::unique_ptr<store::StudyStore> store_, loader_, thumbnail_loader_;
  std::mutex open_mutex_, thumbnail_mutex_;  // one load at a time on each handle
};

}  // namespace

std::unique_ptr<StudyCatalog> open_store_catalog(const StoreCatalogOptions& options) {
  return std::make_unique<StoreCatalog>(options);
}

}  // namespace fdvr
