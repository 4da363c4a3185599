#include <gtest/gtest.h>

#include "platform/display/display.h"
#include "platform/display/kms_select.h"
#include "platform/error.h"

namespace fdvr {
namespace {

std::vector<KmsConnector> sample_card() {
  return {
      {31, "eDP-1", false, {}},
      {33, "HDMI-A-1", true,
       {{1920, 1080, 60.0, true, 0}, {3840, 2160, 30.0, false, 1}, {1920, 1080, 50.0, false, 2}, {1280, 720, 60.0, false, 3}}},
      {35, "DP-1", true, {{2560, 1440, 59.95, false, 0}, {2560, 1440, 143.9, false, 1}, {1920, 1080, 60, false, 2}}},
  };
}

TEST(KmsSelect, FirstConnectedConnectorByDefaultOrTheNamedOne) {
  auto c = sample_card();
  EXPECT_EQ(select_connector(c, ""), 1);
  EXPECT_EQ(select_connector(c, "DP-1"), 2);
}

TEST(KmsSelect, ConnectorErrorsSayWhatIsPresent) {
  auto c = sample_card();
  try {
    select_connector(c, "HDMI-A-2");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("display.kms_connector"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("HDMI-A-1 (connected)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(select_connector(c, "eDP-1"), InputError);  // present but nothing attached
  std::vector<KmsConnector> none = {{1, "HDMI-A-1", false, {}}};
  EXPECT_THROW(select_connector(none, ""), InputError);
  EXPECT_THROW(select_connector({}, ""), InputError);
}

TEST(KmsSelect, PreferredModeWinsElseLargestThenFastest) {
  auto c = sample_card();
  EXPECT_EQ(select_mode(c[1].modes, parse_kms_mode("preferred")), 0);  // not the larger 4K mode
  EXPECT_EQ(select_mode(c[2].modes, parse_kms_mode("")), 1);           // no preferred: 2560x1440 at 144 Hz
}

TEST(KmsSelect, RequestedSizeAndRefresh) {
  auto c = sample_card();
  EXPECT_EQ(select_mode(c[1].modes, parse_kms_mode("1920x1080")), 0);     // highest refresh at that size
  EXPECT_EQ(select_mode(c[1].modes, parse_kms_mode("1920x1080@50")), 2);
  EXPECT_EQ(select_mode(c[2].modes, parse_kms_mode("2560x1440@60")), 0);  // 59.95 is within 0.5 Hz
  EXPECT_THROW(select_mode(c[1].modes, parse_kms_mode("1024x768")), InputError);
  EXPECT_THROW(select_mode(c[1].modes, parse_kms_mode("1920x1080@144")), InputError);
  EXPECT_THROW(select_mode({}, parse_kms_mode("preferred")), InputError);
}

TEST(KmsSelect, ModeTextIsValidated) {
  EXPECT_TRUE(parse_kms_mode("preferred").preferred);
  KmsModeRequest r = parse_kms_mode("3840x2160@29.97");
  EXPECT_EQ(r.width, 3840);
  EXPECT_EQ(r.height, 2160);
  EXPECT_DOUBLE_EQ(r.refresh_hz, 29.97);
  for (const char* bad : {"1920*1080", "big", "1920x", "x1080", "1920x1080@", "1920x1080 60"})
    EXPECT_THROW(parse_kms_mode(bad), InputError) << bad;
}

TEST(DisplayChoice, AutoPrefersDesktopThenKmsThenHeadless) {
  EXPECT_EQ(choose_display_kind(true, true), DisplayKind::Window);
  EXPECT_EQ(choose_display_kind(false, true), DisplayKind::Kms);
  EXPECT_EQ(choose_display_kind(false, false), DisplayKind::Headless);
  EXPECT_EQ(parse_display_kind("kms"), DisplayKind::Kms);
  EXPECT_THROW(parse_display_kind("fullscreen"), InputError);
}

}  // namespace
}  // namespace fdvr
