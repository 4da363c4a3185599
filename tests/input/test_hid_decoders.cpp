#include <gtest/gtest.h>

#include <random>

#include "input/hid/generic_hid.h"
#include "input/hid/shuttle.h"
#include "input/hid/spacemouse.h"
#include "test_util.h"

using namespace fdvr;
using fdvr::test::find_event;
using fdvr::test::hex_bytes;

TEST(SpaceMouse, SplitReports) {
  SpaceMouseDecoder d;
  std::vector<DeviceEvent> ev;
  // Report 1: X = 100, Y = -30, Z = 350; report 2: Ry = -30 (controls reference capture line).
  ASSERT_TRUE(d.decode(hex_bytes("01 64 00 e2 ff 5e 01"), 5, ev));
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(find_event(ev, "tx")->value, 100);
  EXPECT_EQ(find_event(ev, "ty")->value, -30);
  EXPECT_EQ(find_event(ev, "tz")->value, 350);
  EXPECT_EQ(find_event(ev, "tx")->kind, InputKind::Absolute);
  EXPECT_EQ(find_event(ev, "tx")->min, -350);
  EXPECT_EQ(find_event(ev, "tx")->max, 350);
  EXPECT_EQ(find_event(ev, "tx")->time_ns, 5);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("02 00 00 e2 ff 00 00"), 6, ev));
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(find_event(ev, "rx")->value, 0);
  EXPECT_EQ(find_event(ev, "ry")->value, -30);
  EXPECT_EQ(find_event(ev, "rz")->value, 0);
}

TEST(SpaceMouse, CombinedSixAxisReport) {
  SpaceMouseDecoder d;
  std::vector<DeviceEvent> ev;
  ASSERT_TRUE(d.decode(hex_bytes("01 01 00 02 00 03 00 fc ff fb ff 06 00"), 0, ev));
  ASSERT_EQ(ev.size(), 6u);
  const char* names[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  const double values[] = {1, 2, 3, -4, -5, 6};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(find_event(ev, names[i])->value, values[i]) << names[i];
}

TEST(SpaceMouse, ButtonsAndLed) {
  SpaceMouseDecoder d;
  std::vector<DeviceEvent> ev;
  ASSERT_TRUE(d.decode(hex_bytes("03 01 00"), 0, ev));  // left down
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "button.1");
  EXPECT_EQ(ev[0].value, 1);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("03 02 00"), 1, ev));  // left up, right down
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(find_event(ev, "button.1")->value, 0);
  EXPECT_EQ(find_event(ev, "button.2")->value, 1);
  ev.clear();
  // A SpaceMouse Pro's longer bitfield: bit 26 (rotation lock) -> button.27.
  ASSERT_TRUE(d.decode(hex_bytes("03 00 00 00 04"), 2, ev));
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(find_event(ev, "button.2")->value, 0);
  EXPECT_EQ(find_event(ev, "button.27")->value, 1);
  EXPECT_EQ(d.led_report(true), std::vector<std::uint8_t>({0x04, 0x01}));
  EXPECT_EQ(d.led_report(false), std::vector<std::uint8_t>({0x04, 0x00}));
  // Battery report of the wireless models.
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("17 50 00"), 3, ev));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "battery");
  EXPECT_EQ(ev[0].value, 80);
}

TEST(SpaceMouse, ShortLongUnknownAndGarbageAreCounted) {
  SpaceMouseDecoder d;
  std::vector<DeviceEvent> ev;
  EXPECT_FALSE(d.decode(hex_bytes("01 00 00"), 0, ev));                       // short
  EXPECT_FALSE(d.decode(hex_bytes("01 00 00 00 00 00 00 00 00"), 0, ev));     // 9 bytes: neither form
  EXPECT_FALSE(d.decode(hex_bytes("02 00 00 00 00 00 00 00 00 00 00 00 00"), 0, ev));  // long rotation
  EXPECT_FALSE(d.decode(hex_bytes("1c 01 00"), 0, ev));                       // unknown ID
  EXPECT_FALSE(d.decode(hex_bytes("17 ff 00"), 0, ev));                       // battery 255 %
  EXPECT_FALSE(d.decode(std::vector<std::uint8_t>{}, 0, ev));                 // empty
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(d.counters().reports, 6u);
  EXPECT_EQ(d.counters().ignored, 6u);
  EXPECT_NE(d.counters().last_problem.find("empty"), std::string::npos);
}

TEST(SpaceMouse, KnownIds) {
  EXPECT_TRUE(is_3dconnexion_6dof(0x046d, 0xc626));  // SpaceNavigator
  EXPECT_TRUE(is_3dconnexion_6dof(0x256f, 0xc635));  // SpaceMouse Compact
  EXPECT_TRUE(is_3dconnexion_6dof(0x256f, 0xc652));  // Universal Receiver
  EXPECT_FALSE(is_3dconnexion_6dof(0x256f, 0xc650)); // CadMouse
  EXPECT_FALSE(is_3dconnexion_6dof(0x046d, 0xc52b)); // a Logitech receiver
}

TEST(Shuttle, RingJogWrapAndButtons) {
  ShuttleDecoder d(ShuttleModel::Xpress);
  std::vector<DeviceEvent> ev;
  ASSERT_TRUE(d.decode(hex_bytes("00 fe 00 00 00"), 0, ev));  // first: ring at centre, jog reference 254
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "shuttle");
  EXPECT_EQ(ev[0].value, 0);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("00 01 00 00 00"), 1, ev));  // 254 -> 1 through the wrap: +3
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "jog");
  EXPECT_EQ(ev[0].value, 3);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("f9 ff 00 10 01"), 2, ev));  // ring -7, jog -2, buttons 1 and 5 (bits 4, 8)
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(find_event(ev, "shuttle")->value, -7);
  EXPECT_EQ(find_event(ev, "jog")->value, -2);
  EXPECT_EQ(find_event(ev, "button.1")->value, 1);
  EXPECT_EQ(find_event(ev, "button.5")->value, 1);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("00 ff 00 00 00"), 3, ev));  // ring back to centre: seen through hidraw
  EXPECT_EQ(find_event(ev, "shuttle")->value, 0);
  EXPECT_EQ(find_event(ev, "button.1")->value, 0);
}

TEST(Shuttle, ProV2FifteenButtons) {
  ShuttleDecoder d(ShuttleModel::ProV2);
  std::vector<DeviceEvent> ev;
  d.decode(hex_bytes("00 00 00 00 00"), 0, ev);
  ev.clear();
  ASSERT_TRUE(d.decode(hex_bytes("00 00 00 01 40"), 1, ev));  // bits 0 and 14
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(find_event(ev, "button.1"));
  EXPECT_TRUE(find_event(ev, "button.15"));
  ShuttleModel m;
  EXPECT_TRUE(contour_shuttle_model(0x0b33, 0x0030, m));
  EXPECT_EQ(m, ShuttleModel::ProV2);
  EXPECT_TRUE(contour_shuttle_model(0x0b33, 0x0011, m));
  EXPECT_FALSE(contour_shuttle_model(0x0b33, 0x0040, m));
}

TEST(Shuttle, BadReportsCounted) {
  ShuttleDecoder d(ShuttleModel::Xpress);
  std::vector<DeviceEvent> ev;
  EXPECT_FALSE(d.decode(hex_bytes("00 00 00 00"), 0, ev));
  EXPECT_FALSE(d.decode(hex_bytes("00 00 00 00 00 00"), 0, ev));  // the Windows 6-byte form
  EXPECT_FALSE(d.decode(hex_bytes("40 00 00 00 00"), 0, ev));     // ring 64: garbage
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(d.counters().ignored, 3u);
}

TEST(HidDecoders, RandomGarbageNeverCrashes) {
  std::mt19937 rng(1234);
  SpaceMouseDecoder space;
  ShuttleDecoder shuttle(ShuttleModel::ProV2);
  GenericHidDecoder box(parse_report_descriptor(test::synthetic_knob_box_descriptor()));
  GenericHidDecoder pedal(parse_report_descriptor(test::boot_keyboard_descriptor()));
  HidDecoder* decoders[] = {&space, &shuttle, &box, &pedal};
  std::vector<DeviceEvent> ev;
  std::uint64_t accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> r(rng() % 20);
    for (auto& b : r) b = std::uint8_t(rng());
    for (HidDecoder* d : decoders) accepted += d->decode(r, i, ev);
    ev.clear();
  }
  for (HidDecoder* d : decoders) {
    EXPECT_EQ(d->counters().reports, 20000u);
    EXPECT_GT(d->counters().ignored, 0u);
  }
  EXPECT_GT(accepted, 0u);  // some random reports happen to be well-formed
}

TEST(HidDecoders, GenericRejectsWrongSizesAndIds) {
  GenericHidDecoder box(parse_report_descriptor(test::synthetic_knob_box_descriptor()));
  std::vector<DeviceEvent> ev;
  EXPECT_FALSE(box.decode(hex_bytes("01 05"), 0, ev));           // short
  EXPECT_FALSE(box.decode(hex_bytes("01 05 00 00"), 0, ev));     // long
  EXPECT_FALSE(box.decode(hex_bytes("07 05 00"), 0, ev));        // no report 7
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(box.counters().ignored, 3u);
  EXPECT_NE(box.counters().last_problem.find("report ID 7"), std::string::npos);
}
