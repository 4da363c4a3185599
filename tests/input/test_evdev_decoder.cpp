#include <gtest/gtest.h>

#include "input/evdev/evdev_decoder.h"

using namespace fdvr;

TEST(Evdev, PowerMateFrames) {
  EvdevDecoder d;
  std::vector<DeviceEvent> ev;
  d.feed({ev::kRel, ev::kRelDial, 3, 100}, ev);
  EXPECT_TRUE(ev.empty());  // nothing before SYN_REPORT
  d.feed({ev::kKey, ev::kBtn0, 1, 100}, ev);
  d.feed({ev::kSyn, ev::kSynReport, 0, 100}, ev);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].input, "rel.dial");
  EXPECT_EQ(ev[0].kind, InputKind::Relative);
  EXPECT_EQ(ev[0].value, 3);
  EXPECT_EQ(ev[1].input, "btn.0");
  EXPECT_EQ(ev[1].kind, InputKind::Button);
  EXPECT_EQ(ev[1].value, 1);
}

TEST(Evdev, DroppedFramesAutorepeatAndZeroRel) {
  EvdevDecoder d({{0, {0, 255}}});
  std::vector<DeviceEvent> ev;
  d.feed({ev::kRel, ev::kRelDial, 2, 0}, ev);
  d.feed({ev::kSyn, ev::kSynDropped, 0, 0}, ev);  // overflow: the partial frame is discarded
  d.feed({ev::kSyn, ev::kSynReport, 0, 0}, ev);
  EXPECT_TRUE(ev.empty());
  EXPECT_EQ(d.counters().ignored, 1u);
  d.feed({ev::kKey, 48, 2, 1}, ev);               // KEY_B autorepeat: not a new press
  d.feed({ev::kRel, ev::kRelWheel, 0, 1}, ev);    // zero REL (the kernel never sends it): ignored
  d.feed({ev::kAbs, 0, 200, 1}, ev);              // ABS_X with its range
  d.feed({ev::kSyn, ev::kSynReport, 0, 1}, ev);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "abs.x");
  EXPECT_EQ(ev[0].max, 255);
}

TEST(Evdev, InputNames) {
  EXPECT_EQ(evdev_input_name(ev::kKey, 48), "key.b");
  EXPECT_EQ(evdev_input_name(ev::kKey, 30), "key.a");
  EXPECT_EQ(evdev_input_name(ev::kKey, 115), "key.volumeup");
  EXPECT_EQ(evdev_input_name(ev::kKey, 0x102), "btn.2");
  EXPECT_EQ(evdev_input_name(ev::kRel, ev::kRelWheel), "rel.wheel");
  EXPECT_EQ(evdev_input_name(ev::kKey, 500), "btn.500");
  EXPECT_EQ(evdev_input_name(ev::kKey, 183), "key.183");
}

TEST(Evdev, PowerMateLedValue) {
  // Driver defaults at probe: brightness 0x80, speed 255, table 0, pulse asleep.
  EXPECT_EQ(powermate_led_value(0x80, 255, 0, true, false), 0x80 | 255 << 8 | 1 << 19);
  EXPECT_EQ(powermate_led_value(999, 9999, 7), 255 | 510 << 8 | 2 << 17);  // clamped
}
