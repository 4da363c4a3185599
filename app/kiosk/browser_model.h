// The study browser without a screen: the rows it shows (a header per study, a row per series), the selection
// that knobs, jogs, dials, keys, the mouse and touch move, and the rule that chooses a preset for a series.
#pragma once

#include <string>
#include <vector>

#include "app/scene/scene.h"
#include "browser_catalog.h"

namespace fdvr {

struct BrowserRow {
  bool header = false;      // a study line (not selectable)
  int study = -1, series = -1;
};

class BrowserModel {
 public:
  // Replaces the list (a periodic refresh), keeping the selection on the same series where it still exists.
  void set_studies(std::vector<CatalogStudy> studies);
  const std::vector<CatalogStudy>& studies() const { return studies_; }
  const std::vector<BrowserRow>& rows() const { return rows_; }

  // Moves the selection by `steps` series (fractions accumulate: a 3D mouse's tilt integrates over time);
  // clamped at both ends. Returns whether the selection changed.
  bool move(double steps);
  bool select_row(int row);   // a click or tap; false for a header or out of range
  int selected_row() const { return selected_; }
  const CatalogSeries* selected() const;
  const CatalogStudy* selected_study() const;

 private:
  std::vector<CatalogStudy> studies_;
  std::vector<BrowserRow> rows_;
  int selected_ = -1;  // index into rows_ (a series row), -1 when there is none
  double fraction_ = 0;
};

// The preset rule, in this order (README "Study browser"):
//   1. not CT (MR, PT, ..., or no modality): "raw" - no HU preset; a window on the volume's own values
//   2. CT whose series description or body part names angiography (ANGIO, CTA, ARTER, AORT, RUNOFF, PE PROTOCOL,
//      CAROTID, COW): "ct-angiography"
//   3. CT whose description or body part names bone (BONE, SPINE, SKELET, FRACTURE, ORTHO, TEMPORAL, SINUS,
//      "OSTEO", or a sharp bone kernel name "B70".."B80", "BONEPLUS"): "bone"
//   4. other CT: "soft-tissue"
// Case-insensitive substring matches.
std::string preset_for_series(const CatalogSeries& series);

// The scene for an opened series: its volume (a store series by UID) with the preset chosen above; for "raw",
// a single-material TF whose opacity ramps over the volume's 50th to 99.5th percentile.
Scene scene_for_series(const CatalogSeries& series, const Volume& volume, const std::string& preset);

std::string format_study_date(const std::string& yyyymmdd);  // "2026-12-15", or "no date"

}  // namespace fdvr
