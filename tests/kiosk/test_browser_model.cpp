// The study browser's list and selection, and the preset rule (app/kiosk/browser_model.h), without a screen.
#include <gtest/gtest.h>

#include "app/kiosk/browser_model.h"

namespace fdvr {
namespace {

CatalogSeries series(const std::string& uid, const std::string& modality, const std::string& desc,
                     const std::string& body = "") {
  CatalogSeries s;
  s.uid = uid, s.modality = modality, s.description = desc, s.body_part = body, s.ready = true;
  return s;
}

TEST(BrowserModel, SelectionSkipsStudyHeadersStopsAtTheEndsAndSurvivesARefresh) {
  BrowserModel m;
  CatalogStudy a, b;
  a.uid = "A", a.series = {series("a1", "CT", ""), series("a2", "CT", "")};
  b.uid = "B", b.series = {series("b1", "MR", "")};
  m.set_studies({a, b});
  ASSERT_EQ(m.rows().size(), 5u);  // header, a1, a2, header, b1
  ASSERT_EQ(m.selected()->uid, "a1");
  EXPECT_TRUE(m.move(2));
  EXPECT_EQ(m.selected()->uid, "b1");  // over the second study's header
  EXPECT_FALSE(m.move(1));             // at the end: stays
  EXPECT_TRUE(m.move(-1));
  EXPECT_EQ(m.selected()->uid, "a2");
  EXPECT_FALSE(m.move(-0.4));  // a 3D mouse's tilt: fractions add up
  EXPECT_TRUE(m.move(-0.7));
  EXPECT_EQ(m.selected()->uid, "a1");
  EXPECT_FALSE(m.select_row(0));  // a header is not selectable
  EXPECT_TRUE(m.select_row(4));
  // A refresh that puts a new study first keeps the selection on the same series.
  CatalogStudy c;
  c.uid = "C", c.series = {series("c1", "CT", "")};
  m.set_studies({c, a, b});
  EXPECT_EQ(m.selected()->uid, "b1");
  m.set_studies({});
  EXPECT_EQ(m.selected(), nullptr);
  EXPECT_FALSE(m.move(1));
}

TEST(BrowserModel, PresetRuleFromModalityAndBodyPart) {
  EXPECT_EQ(preset_for_series(series("1", "CT", "CTA Circle of Willis")), "ct-angiography");
  EXPECT_EQ(preset_for_series(series("1", "CT", "Thorax", "AORTA")), "ct-angiography");
  EXPECT_EQ(preset_for_series(series("1", "CT", "Head bone")), "bone");
  EXPECT_EQ(preset_for_series(series("1", "CT", "Axial 1mm", "LSPINE")), "bone");
  EXPECT_EQ(preset_for_series(series("1", "CT", "Abdomen venous", "ABDOMEN")), "soft-tissue");
  EXPECT_EQ(preset_for_series(series("1", "MR", "T1 angio")), "raw");  // not CT: raw, whatever the words
  EXPECT_EQ(preset_for_series(series("1", "", "")), "raw");
}

TEST(BrowserModel, RawWindowRampsOverTheVolumesUpperValues) {
  Volume v;
  v.dims = {10, 10, 10};
  v.units = "raw";
  v.voxels.resize(1000);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(i);  // 0..999
  Scene s = scene_for_series(series("9.9", "MR", "T2"), v, "raw");
  ASSERT_EQ(s.tf.materials.size(), 1u);
  EXPECT_EQ(s.tf.units, "raw");
  const auto& o = s.tf.materials[0].opacity;
  EXPECT_NEAR(o.front().value, 499.5, 1.0);  // the median
  EXPECT_NEAR(o.back().value, 994.0, 1.5);   // the 99.5th percentile
  EXPECT_EQ(s.origin, "store:9.9");
  Volume hu = v;
  hu.units = "HU";
  EXPECT_EQ(scene_for_series(series("9.9", "CT", "Head bone"), hu, "bone").tf_preset, "bone");
}

}  // namespace
}  // namespace fdvr
