// describe_volume_json: the fields a script reads, with the volume's own numbers.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "platform/io/volume_io.h"

namespace fdvr {
namespace {

TEST(VolumeJson, DescribesGeometryValuesAndUnits) {
  Volume v;
  v.dims = {3, 2, 2};
  v.voxels = {-1000, 0, 5, 7, 9, 1200, 3, 3, 3, 3, 3, 3};
  v.index_to_patient.A = Mat3{{{0.f, 0.f, 2.f}, {0.5f, 0.f, 0.f}, {0.f, -0.5f, 0.f}}};
  v.index_to_patient.t = {1.f, 2.f, 3.f};
  v.units = "HU";
  v.source = "phantom";
  auto j = nlohmann::json::parse(describe_volume_json(v));
  EXPECT_EQ(j["dims"], nlohmann::json({3, 2, 2}));
  EXPECT_EQ(j["coordinate_system"], "LPS");
  EXPECT_EQ(j["units"], "HU");
  EXPECT_EQ(j["source"], "phantom");
  EXPECT_FLOAT_EQ(j["spacing_mm"][0].get<float>(), 0.5f);
  EXPECT_FLOAT_EQ(j["spacing_mm"][2].get<float>(), 2.f);
  EXPECT_FLOAT_EQ(j["origin_mm"][1].get<float>(), 2.f);
  EXPECT_FLOAT_EQ(j["direction_columns"][0][1].get<float>(), 1.f);   // i runs along +y
  EXPECT_FLOAT_EQ(j["direction_columns"][1][2].get<float>(), -1.f);  // j along -z
  EXPECT_FLOAT_EQ(j["direction_columns"][2][0].get<float>(), 1.f);   // k along +x
  EXPECT_FLOAT_EQ(j["index_to_patient"][0][2].get<float>(), 2.f);
  EXPECT_FLOAT_EQ(j["index_to_patient"][2][3].get<float>(), 3.f);
  EXPECT_FLOAT_EQ(j["value_range"][0].get<float>(), -1000.f);
  EXPECT_FLOAT_EQ(j["value_range"][1].get<float>(), 1200.f);
  EXPECT_EQ(j["voxel_count"], 12);
}

}  // namespace
}  // namespace fdvr
