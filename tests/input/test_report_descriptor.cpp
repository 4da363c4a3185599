#include <gtest/gtest.h>

#include "input/hid/generic_hid.h"
#include "input/hid/report_descriptor.h"
#include "platform/error.h"
#include "test_util.h"

using namespace fdvr;
using fdvr::test::hex_bytes;

TEST(ReportDescriptor, SpaceNavigatorFields) {
  ReportDescriptor d = parse_report_descriptor(test::spacenavigator_descriptor());
  EXPECT_TRUE(d.uses_report_ids);
  ASSERT_EQ(d.applications.size(), 1u);
  EXPECT_EQ(d.applications[0], hid_usage(0x01, 0x08));  // Multi-axis Controller
  // Report 1: X Y Z, 16 bit, -350..350, declared Relative (the flag lies: it is deflection).
  const HidField* translation = nullptr;
  const HidField* rotation = nullptr;
  const HidField* buttons = nullptr;
  const HidField* led = nullptr;
  for (const HidField& f : d.fields) {
    if (f.type == HidReportType::Input && f.report_id == 1) translation = &f;
    if (f.type == HidReportType::Input && f.report_id == 2) rotation = &f;
    if (f.type == HidReportType::Input && f.report_id == 3 && !f.is_constant()) buttons = &f;
    if (f.type == HidReportType::Output && f.report_id == 4 && !f.is_constant()) led = &f;
  }
  ASSERT_TRUE(translation && rotation && buttons && led);
  EXPECT_EQ(translation->bit_size, 16u);
  EXPECT_EQ(translation->count, 3u);
  EXPECT_EQ(translation->logical_min, -350);
  EXPECT_EQ(translation->logical_max, 350);
  EXPECT_EQ(translation->physical_min, -1400);
  EXPECT_EQ(translation->physical_max, 1400);
  EXPECT_EQ(translation->unit_exponent, -4);
  EXPECT_TRUE(translation->is_relative());
  EXPECT_EQ(translation->usage(0), hid_usage(0x01, 0x30));
  EXPECT_EQ(translation->usage(2), hid_usage(0x01, 0x32));
  EXPECT_EQ(rotation->usage(0), hid_usage(0x01, 0x33));
  EXPECT_EQ(rotation->usage(2), hid_usage(0x01, 0x35));
  EXPECT_EQ(buttons->count, 2u);
  EXPECT_EQ(buttons->usage(0), hid_usage(0x09, 1));
  EXPECT_EQ(buttons->usage(1), hid_usage(0x09, 2));
  EXPECT_EQ(led->usage(0), hid_usage(0x08, 0x4b));
  // Report sizes as read from hidraw (ID byte included): 7, 7, 3; output 4 is 2 bytes.
  EXPECT_EQ(d.report_bytes(HidReportType::Input, 1), 7u);
  EXPECT_EQ(d.report_bytes(HidReportType::Input, 2), 7u);
  EXPECT_EQ(d.report_bytes(HidReportType::Input, 3), 3u);
  EXPECT_EQ(d.report_bytes(HidReportType::Output, 4), 2u);
}

TEST(ReportDescriptor, BootKeyboardPedal) {
  ReportDescriptor d = parse_report_descriptor(test::boot_keyboard_descriptor());
  EXPECT_FALSE(d.uses_report_ids);
  EXPECT_EQ(d.report_bytes(HidReportType::Input, 0), 8u);   // modifiers, reserved, 6 keys
  EXPECT_EQ(d.report_bytes(HidReportType::Output, 0), 1u);  // 5 LEDs + 3 pad
  const HidField& modifiers = d.fields[0];
  EXPECT_TRUE(modifiers.is_variable());
  EXPECT_EQ(modifiers.count, 8u);
  EXPECT_EQ(modifiers.usage(0), hid_usage(0x07, 0xe0));
  EXPECT_EQ(modifiers.usage(7), hid_usage(0x07, 0xe7));
  const HidField* keys = nullptr;
  for (const HidField& f : d.fields)
    if (f.type == HidReportType::Input && !f.is_constant() && !f.is_variable()) keys = &f;
  ASSERT_TRUE(keys);
  EXPECT_EQ(keys->bit_offset, 16u);
  EXPECT_EQ(keys->count, 6u);
  EXPECT_EQ(keys->logical_max, 101);
  EXPECT_EQ(keys->usage(5), hid_usage(0x07, 5));  // array index 5 -> usage 0x05 (key b)
}

TEST(ReportDescriptor, PedalThroughGenericMapper) {
  GenericHidDecoder pedal(parse_report_descriptor(test::boot_keyboard_descriptor()));
  std::vector<DeviceEvent> ev;
  ASSERT_TRUE(pedal.decode(hex_bytes("00 00 05 00 00 00 00 00"), 1, ev));  // 'b' down
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "key.b");
  EXPECT_EQ(ev[0].value, 1.0);
  ev.clear();
  ASSERT_TRUE(pedal.decode(hex_bytes("02 00 05 04 00 00 00 00"), 2, ev));  // + left shift, + 'a'
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(test::find_event(ev, "key.leftshift"));
  EXPECT_TRUE(test::find_event(ev, "key.a"));
  ev.clear();
  ASSERT_TRUE(pedal.decode(hex_bytes("00 00 00 00 00 00 00 00"), 3, ev));  // all released
  EXPECT_EQ(ev.size(), 3u);
  for (const DeviceEvent& e : ev) EXPECT_EQ(e.value, 0.0);
  // Phantom state (roll-over error code 0x01 in every slot) is not a key.
  ev.clear();
  EXPECT_TRUE(pedal.decode(hex_bytes("00 00 01 01 01 01 01 01"), 4, ev));
  EXPECT_TRUE(ev.empty());
  // LED output report: the first LED (Num Lock) bit.
  EXPECT_EQ(pedal.led_report(true), std::vector<std::uint8_t>({0x01}));
}

TEST(ReportDescriptor, UnknownKnobBoxMappedByConfigAlone) {
  GenericHidOptions options;
  options.rename["dial"] = "knob";
  GenericHidDecoder box(parse_report_descriptor(test::synthetic_knob_box_descriptor()), options);
  std::vector<HidInputInfo> inputs = box.inputs();
  auto has = [&](const std::string& n, InputKind k) {
    for (auto& i : inputs)
      if (i.name == n && i.kind == k) return true;
    return false;
  };
  EXPECT_TRUE(has("knob", InputKind::Relative));
  EXPECT_TRUE(has("button.1", InputKind::Button));
  EXPECT_TRUE(has("slider", InputKind::Absolute));
  std::vector<DeviceEvent> ev;
  ASSERT_TRUE(box.decode(hex_bytes("01 fd 01"), 10, ev));  // knob -3, button 1 down
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].input, "knob");
  EXPECT_EQ(ev[0].kind, InputKind::Relative);
  EXPECT_EQ(ev[0].value, -3.0);
  EXPECT_EQ(ev[1].input, "button.1");
  ev.clear();
  ASSERT_TRUE(box.decode(hex_bytes("01 00 01"), 11, ev));  // no motion, button held: nothing new
  EXPECT_TRUE(ev.empty());
  ASSERT_TRUE(box.decode(hex_bytes("02 ff 03 e9 00"), 12, ev));  // slider 1023, Volume Increment
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].input, "slider");
  EXPECT_EQ(ev[0].value, 1023.0);
  EXPECT_EQ(ev[0].max, 1023.0);
  EXPECT_EQ(ev[1].input, "consumer.volume_up");
  EXPECT_EQ(ev[1].value, 1.0);
}

TEST(ReportDescriptor, CounterOverrideGivesWrappedSteps) {
  // A jog byte declared absolute 0..255: as a counter, 254 -> 1 is +3 detents.
  auto desc = hex_bytes("05 01 09 37 15 00 26 ff 00 75 08 95 01 81 02");
  GenericHidOptions options;
  options.counters.insert("dial");
  GenericHidDecoder jog(parse_report_descriptor(desc), options);
  std::vector<DeviceEvent> ev;
  jog.decode(hex_bytes("fe"), 0, ev);
  EXPECT_TRUE(ev.empty());  // first report only sets the reference
  jog.decode(hex_bytes("01"), 1, ev);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].value, 3.0);
  ev.clear();
  jog.decode(hex_bytes("fb"), 2, ev);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].value, -6.0);
}

TEST(ReportDescriptor, RadialControllerInDegrees) {
  // Windows sample radial controller: Dial 15 bit, -3600..3600, unit degrees, exponent -1 (0.1 degree).
  auto desc = hex_bytes(
      "05 01 09 0e a1 01 85 01 05 0d 09 21 a1 00 05 09 09 01 95 01 75 01 15 00 25 01 81 02 "
      "05 01 09 37 95 01 75 0f 55 0f 65 14 36 f0 f1 46 10 0e 16 f0 f1 26 10 0e 81 06 c0 c0");
  GenericHidDecoder dial = make_radial_decoder(parse_report_descriptor(desc));
  std::vector<DeviceEvent> ev;
  // +25 units = +2.5 degrees, button up: bits = button(1) | dial(15) << 1.
  std::uint16_t raw = std::uint16_t(25 << 1);
  ASSERT_TRUE(dial.decode({0x01, std::uint8_t(raw & 0xff), std::uint8_t(raw >> 8)}, 0, ev));
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "dial");
  EXPECT_NEAR(ev[0].value, 2.5, 1e-12);
  ev.clear();
  raw = std::uint16_t((std::uint16_t(-10) << 1) | 1);  // -1 degree, button pressed
  ASSERT_TRUE(dial.decode({0x01, std::uint8_t(raw & 0xff), std::uint8_t(raw >> 8)}, 1, ev));
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_NEAR(test::find_event(ev, "dial")->value, -1.0, 1e-12);
  EXPECT_EQ(test::find_event(ev, "button.1")->value, 1.0);
  EXPECT_THROW(make_radial_decoder(parse_report_descriptor(test::boot_keyboard_descriptor())), InputError);
}

TEST(ReportDescriptor, MalformedDescriptorsThrowWithOffset) {
  try {
    parse_report_descriptor(hex_bytes("05 01 09 08 a1 01 26 5e"));  // 2-byte item cut after one byte
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 6"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_report_descriptor(hex_bytes("c0")), InputError);        // End Collection first
  EXPECT_THROW(parse_report_descriptor(hex_bytes("b4")), InputError);        // Pop without Push
  EXPECT_THROW(parse_report_descriptor(hex_bytes("75 40 95 01 81 02")), InputError);  // 64-bit field
  // Push/Pop restore globals; a long item is skipped.
  auto d = parse_report_descriptor(hex_bytes("75 08 95 02 a4 75 10 b4 fe 02 10 aa bb 09 30 09 31 81 02"));
  ASSERT_EQ(d.fields.size(), 1u);
  EXPECT_EQ(d.fields[0].bit_size, 8u);
}

TEST(ReportDescriptor, ExtractBitsSignExtendsAndBoundsChecks) {
  std::uint8_t data[] = {0xa2, 0xfe};  // -350 little-endian
  std::int64_t v = 0;
  ASSERT_TRUE(extract_bits(data, 2, 0, 16, true, v));
  EXPECT_EQ(v, -350);
  ASSERT_TRUE(extract_bits(data, 2, 0, 16, false, v));
  EXPECT_EQ(v, 0xfea2);
  ASSERT_TRUE(extract_bits(data, 2, 4, 4, false, v));
  EXPECT_EQ(v, 0xa);
  EXPECT_FALSE(extract_bits(data, 2, 9, 8, false, v));
}
