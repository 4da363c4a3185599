#include <gtest/gtest.h>

#include "input/replay/recordings.h"
#include "platform/error.h"
#include "test_util.h"

using namespace fdvr;

TEST(Recordings, HidRecorderFixture) {
  auto recs = parse_hid_recording(read_text_file(test::fixture("spacenavigator.hid")), "spacenavigator.hid");
  ASSERT_EQ(recs.size(), 1u);
  const HidRecording& r = recs[0];
  EXPECT_EQ(r.identity.vid, 0x046d);
  EXPECT_EQ(r.identity.pid, 0xc626);
  EXPECT_EQ(r.identity.bus, 3);
  EXPECT_EQ(r.identity.name, "3Dconnexion SpaceNavigator");
  EXPECT_EQ(r.descriptor, test::spacenavigator_descriptor());
  ASSERT_GT(r.records.size(), 60u);
  EXPECT_EQ(r.records[1].time_ns, 8'000'000);
  EXPECT_EQ(r.records[1].bytes, test::hex_bytes("02 00 00 00 00 af 00"));
  EXPECT_FALSE(r.truncated);
}

TEST(Recordings, HidWriterRoundTrip) {
  DeviceIdentity id{3, 0x0b33, 0x0020, "Contour Design ShuttleXpress", "usb-1"};
  std::vector<std::uint8_t> desc = {0x05, 0x0c, 0x09, 0x01, 0xa1, 0x01, 0xc0};
  std::uint8_t report[] = {0x07, 0xff, 0x00, 0x10, 0x00};
  std::string text = hid_recording_header(id, desc) + hid_recording_event(1'234'567'000, report, 5);
  EXPECT_NE(text.find("E: 000001.234567 5 07 ff 00 10 00"), std::string::npos) << text;
  auto back = parse_hid_recording(text, "x");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].identity.pid, 0x0020);
  EXPECT_EQ(back[0].identity.name, id.name);
  EXPECT_EQ(back[0].descriptor, desc);
  ASSERT_EQ(back[0].records.size(), 1u);
  EXPECT_EQ(back[0].records[0].time_ns, 1'234'567'000);
  EXPECT_EQ(back[0].records[0].bytes, std::vector<std::uint8_t>(report, report + 5));
}

TEST(Recordings, MalformedLinesNameFileAndLine) {
  try {
    parse_hid_recording("R: 2 05 01\nE: 000000.000000 3 01 02\n", "bad.hid");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.hid:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_hid_recording("R: 2 05 zz\n", "bad.hid"), InputError);
  EXPECT_THROW(parse_hid_recording("N: no descriptor\nE: 0.0 1 00\n", "bad.hid"), InputError);
  EXPECT_THROW(parse_evemu_recording("# EVEMU 1.3\nE: 0.1 0002 0007 x\n", "bad.evemu"), InputError);
  EXPECT_THROW(parse_gpio_recording("# focusdvr-gpio-edges 1\nN: k\nE: 0.1 2 1\n", "bad.edges"), InputError);
  EXPECT_THROW(detect_recording_format("hello\n", "what.txt"), InputError);
}

TEST(Recordings, CutOffCaptureIsTruncatedNotAnError) {
  auto recs = parse_hid_recording(read_text_file(test::fixture("shuttlexpress_cut.hid")), "cut");
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_TRUE(recs[0].truncated);
  EXPECT_EQ(recs[0].records.size(), 13u);
}

TEST(Recordings, EvemuFixtureAndRoundTrip) {
  EvdevRecording r = parse_evemu_recording(read_text_file(test::fixture("powermate.evemu")), "pm");
  EXPECT_EQ(r.identity.vid, 0x077d);
  EXPECT_EQ(r.identity.pid, 0x0410);
  EXPECT_EQ(r.identity.name, "Griffin PowerMate");
  ASSERT_EQ(r.records.size(), 18u);
  EXPECT_EQ(r.records[0].event.type, 2);
  EXPECT_EQ(r.records[0].event.code, 7);
  EXPECT_EQ(r.records[0].event.value, 1);
  EXPECT_EQ(r.records[10].event.value, -1);
  EXPECT_EQ(r.records[0].event.time_ns, 500'000'000);
  EvdevEvent e{3, 0, -42, 2'000'001'000};
  std::string text = evemu_recording_header({3, 1, 2, "pedal", ""}, {{0, {-100, 100}}}) + evemu_recording_event(e);
  EvdevRecording back = parse_evemu_recording(text, "x");
  ASSERT_EQ(back.records.size(), 1u);
  EXPECT_EQ(back.records[0].event.value, -42);
  EXPECT_EQ(back.records[0].event.time_ns, 2'000'001'000);
  EXPECT_EQ(back.abs.at(0).min, -100);
}

TEST(Recordings, GpioEdgeLogRoundTrip) {
  std::string text = gpio_recording_header("knob", {1, 0}) + gpio_recording_event(1'000'000'007, 1, 1) + "# focusdvr: unplug\n";
  GpioRecording r = parse_gpio_recording(text, "x");
  EXPECT_EQ(r.device_name, "knob");
  EXPECT_EQ(r.initial_levels, std::vector<int>({1, 0}));
  ASSERT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.records[0].time_ns, 1'000'000'007);
  EXPECT_EQ(r.records[0].line, 1);
  EXPECT_EQ(r.records[1].kind, RecordKind::Unplug);
  EXPECT_EQ(detect_recording_format(text, "x"), RecordingFormat::GpioEdges);
}
