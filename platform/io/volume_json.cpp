// --describe-volume: what a volume is, in JSON, so people and scripts can check a load before rendering.
#include <nlohmann/json.hpp>

#include "platform/io/volume_io.h"

namespace fdvr {

std::string describe_volume_json(const Volume& v) {
  using nlohmann::json;
  const Affine& a = v.index_to_patient;
  Vec3 spacing = v.spacing();
  json direction = json::array();  // unit columns: the patient direction of increasing i, j, k
  for (int c = 0; c < 3; ++c) {
    Vec3 col = a.A.column(c);
    float l = length(col);
    direction.push_back(l > 0 ? json::array({col.x / l, col.y / l, col.z / l}) : json::array({0, 0, 0}));
  }
  json affine = json::array();  // 4x4 row-major, voxel index -> patient mm
  for (int r = 0; r < 3; ++r) affine.push_back({a.A.m[r][0], a.A.m[r][1], a.A.m[r][2], a.t[r]});
  affine.push_back({0, 0, 0, 1});
  float lo, hi;
  value_range(v, lo, hi);
  json j = {
      {"source", v.source},
      {"dims", {v.dims.x, v.dims.y, v.dims.z}},
      {"spacing_mm", {spacing.x, spacing.y, spacing.z}},
      {"origin_mm", {a.t.x, a.t.y, a.t.z}},
      {"direction_columns", direction},
      {"index_to_patient", affine},
      {"coordinate_system", "LPS"},
      {"units", v.units},
      {"value_range", {lo, hi}},
      {"voxel_count", v.voxel_count()},
  };
  if (!v.format.empty()) j["format"] = v.format;
  if (!v.modality.empty()) j["modality"] = v.modality;
  if (!v.series_uid.empty()) j["series_uid"] = v.series_uid;
  return j.dump(2);
}

}  // namespace fdvr
