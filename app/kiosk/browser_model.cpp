#include "browser_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "app/scene/scene_build.h"

namespace fdvr {

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool names_any(const CatalogSeries& s, const std::vector<std::string>& words) {
  const std::string text = upper(s.description) + " | " + upper(s.body_part);
  for (const std::string& w : words)
    if (text.find(w) != std::string::npos) return true;
  return false;
}

}  // namespace

void BrowserModel::set_studies(std::vector<CatalogStudy> studies) {
  std::string keep;
  if (const CatalogSeries* s = selected()) keep = s->uid;
  studies_ = std::move(studies);
  rows_.clear();
  selected_ = -1;
  for (size_t i = 0; i < studies_.size(); ++i) {
    rows_.push_back({true, int(i), -1});
    for (size_t j = 0; j < studies_[i].series.size(); ++j) {
      rows_.push_back({false, int(i), int(j)});
      if (studies_[i].series[j].uid == keep) selected_ = int(rows_.size()) - 1;
    }
  }
  if (selected_ < 0)
    for (size_t r = 0; r < rows_.size() && selected_ < 0; ++r)
      if (!rows_[r].header) selected_ = int(r);
}

bool BrowserModel::move(double steps) {
  fraction_ += steps;
  // Whole steps; a sum that is an integer but for rounding (a dial's 15 degrees x 1/15) counts as that integer.
  const double nearest = std::round(fraction_);
  int whole = std::fabs(fraction_ - nearest) < 1e-3 ? int(nearest) : int(std::trunc(fraction_));
  fraction_ -= whole;
  const int before = selected_;
  while (whole != 0 && selected_ >= 0) {
    const int dir = whole > 0 ? 1 : -1;
    int r = selected_ + dir;
    while (r >= 0 && r < int(rows_.size()) && rows_[size_t(r)].header) r += dir;
    if (r < 0 || r >= int(rows_.size())) {  // at an end: stop there, drop the rest
      fraction_ = 0;
      break;
    }
    selected_ = r;
    whole -= dir;
  }
  return selected_ != before;
}

bool BrowserModel::select_row(int row) {
  if (row < 0 || row >= int(rows_.size()) || rows_[size_t(row)].header) return false;
  selected_ = row;
  fraction_ = 0;
  return true;
}

const CatalogSeries* BrowserModel::selected() const {
  if (selected_ < 0) return nullptr;
  const BrowserRow& r = rows_[size_t(selected_)];
  return &studies_[size_t(r.study)].series[size_t(r.series)];
}

const CatalogStudy* BrowserModel::selected_study() const {
  if (selected_ < 0) return nullptr;
  return &studies_[size_t(rows_[size_t(selected_)].study)];
}

std::string preset_for_series(const CatalogSeries& s) {
  if (upper(s.modality) != "CT") return "raw";
  if (names_any(s, {"ANGIO", "CTA", "ARTER", "AORT", "RUNOFF", "PE PROTOCOL", "CAROTID", "COW"})) return "ct-angiography";
  if (names_any(s, {"BONE", "SPINE", "SKELET", "FRACTURE", "ORTHO", "TEMPORAL", "SINUS", "OSTEO", "B70", "B75", "B80"}))
    return "bone";
  return "soft-tissue";
}

Scene scene_for_series(const CatalogSeries& series, const Volume& volume, const std::string& preset) {
  Scene s = default_scene();
  s.origin = "store:" + series.uid;  // names the series (state files, the state dump)
  s.volume.source = "store:" + series.uid;
  s.volume.series_uid = series.uid;
  s.effects.shading = true;
  if (preset != "raw" && volume.units == "HU") {
    apply_preset(s, preset);
    return s;
  }
  // Raw values (MR, or a CT without a known HU mapping): one material over the volume's upper values.
  std::vector<float> v(volume.voxels.begin(), volume.voxels.end());
  float lo = 0, hi = 1;
  if (!v.empty()) {
    auto at = [&](double q) {
      const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1)));
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
      return v[k];
    };
    lo = at(0.5), hi = at(0.995);
    if (!(hi > lo)) hi = lo + 1;
  }
  TransferFunction tf;
  tf.units = volume.units;
  Material m;
  m.name = "tissue";
  m.color = {0.95f, 0.9f, 0.85f};
  m.opacity = {{lo, 0.f}, {lo + 0.5f * (hi - lo), 0.08f}, {hi, 0.6f}};
  tf.materials.push_back(m);
  s.tf = tf;
  s.tf_preset.clear();
  return s;
}

std::string format_study_date(const std::string& d) {
  if (d.size() != 8) return d.empty() ? "no date" : d;
  return d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2);
}

}  // namespace fdvr
