#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <thread>

#include "input/bindings/binding_engine.h"
#include "input/bindings/bindings_file.h"
#include "input/hub/coalesce.h"
#include "input/hub/input_hub.h"
#include "input/replay/recordings.h"
#include "platform/error.h"
#include "test_util.h"

using namespace fdvr;

namespace {
constexpr std::int64_t kSec = 1'000'000'000;

double total(const std::vector<ControlEvent>& events, const std::string& control, ControlChange change) {
  double s = 0;
  for (const ControlEvent& e : events)
    if (e.control == control && e.change == change) s += change == ControlChange::Trigger ? 1 : e.value;
  return s;
}

// Polls like a 60 Hz render loop from `from` to `to`, collecting everything.
std::vector<ControlEvent> run(InputHub& hub, std::int64_t from, std::int64_t to) {
  std::vector<ControlEvent> all;
  for (std::int64_t t = from; t <= to; t += kSec / 60) {
    auto got = hub.poll(t);
    all.insert(all.end(), got.begin(), got.end());
  }
  return all;
}

const DeviceStatus& status_of(const std::vector<DeviceStatus>& s, const std::string& name) {
  for (const DeviceStatus& d : s)
    if (d.name == name) return d;
  throw std::runtime_error("no device " + name);
}
}  // namespace

TEST(Hub, SpaceNavigatorReplayGivesExpectedYawAndPick) {
  InputHub hub;
  hub.load_bindings(test::shipped_bindings("spacemouse.toml"));
  hub.add_replay(test::fixture("spacenavigator.hid"));
  auto events = run(hub, 10 * kSec, 12 * kSec);
  EXPECT_TRUE(hub.replays_finished());
  // rz = 175 of 350 held from 8 ms to 500 ms of the capture (0.492 s), shaped as the shipped binding says.
  BindingsConfig cfg = load_bindings_file(test::shipped_bindings("spacemouse.toml"));
  const BindingConfig* yaw = nullptr;
  for (auto& b : cfg.devices[0].bindings)
    if (b.control == "camera.yaw") yaw = &b;
  ASSERT_TRUE(yaw);
  double expected = shape_value(*yaw, 0.5) * yaw->sensitivity * 0.492;
  EXPECT_NEAR(total(events, "camera.yaw", ControlChange::Relative), expected, 1e-9);
  EXPECT_EQ(total(events, "camera.pitch", ControlChange::Relative), 0.0);
  EXPECT_EQ(total(events, "focus.pick", ControlChange::Trigger), 1.0);
  auto st = hub.device_status();
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].state, DeviceState::Ended);
  EXPECT_TRUE(st[0].replay);
  EXPECT_EQ(st[0].ignored_reports, 2u);  // the unknown-ID and the short report in the capture
  EXPECT_EQ(st[0].reports, 70u);
}

TEST(Hub, ReplayResultDoesNotDependOnPollRate) {
  auto yaw_with_step = [](std::int64_t step) {
    InputHub hub;
    hub.load_bindings(test::shipped_bindings("spacemouse.toml"));
    hub.add_replay(test::fixture("spacenavigator.hid"));
    double yaw = 0;
    for (std::int64_t t = 0; t <= 2 * kSec; t += step) yaw += total(hub.poll(t), "camera.yaw", ControlChange::Relative);
    return yaw;
  };
  EXPECT_NEAR(yaw_with_step(kSec / 240), yaw_with_step(kSec / 30), 1e-9);
}

TEST(Hub, UnplugAndReplugMidReplayIsSurvived) {
  InputHub hub;
  hub.load_bindings(test::shipped_bindings("shuttle.toml"));
  hub.add_replay(test::fixture("shuttlexpress_unplug.hid"));
  std::vector<ControlEvent> before = run(hub, 0, kSec * 7 / 10);  // up to just before the unplug marker (0.75 s)
  EXPECT_EQ(total(before, "material.blur", ControlChange::Relative), 10.0);  // through the 255 -> 0 wrap
  double aperture = total(before, "aperture", ControlChange::Relative);
  auto mid = run(hub, kSec * 7 / 10 + kSec / 60, kSec * 3 / 2);  // unplugged and back
  aperture += total(mid, "aperture", ControlChange::Relative);
  // The ring was at +7 (n = 1, curve power 2 -> 1) for 0.2 s at 6 mm/s.
  EXPECT_NEAR(aperture, 6.0 * 0.2, 1e-9);
  auto after = run(hub, kSec * 3 / 2 + kSec / 60, 3 * kSec);
  // After replug the first report only sets the jog reference (counter restarted at 17): 3 detents more.
  EXPECT_EQ(total(mid, "material.blur", ControlChange::Relative) + total(after, "material.blur", ControlChange::Relative), 3.0);
  EXPECT_EQ(total(after, "material.select", ControlChange::Relative), -1.0);  // button 1
  auto st = hub.device_status();
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].connects, 2u);
  EXPECT_EQ(st[0].state, DeviceState::Ended);
}

TEST(Hub, CutOffCaptureEndsDisconnectedAndReleasesDeflection) {
  InputHub hub;
  hub.load_bindings(test::shipped_bindings("shuttle.toml"));
  hub.add_replay(test::fixture("shuttlexpress_cut.hid"));
  // The capture is cut while the ring is back at centre; the device shows as disconnected afterwards.
  run(hub, 0, 2 * kSec);
  auto st = hub.device_status();
  EXPECT_EQ(st[0].state, DeviceState::Disconnected);
  EXPECT_NE(st[0].message.find("cut off"), std::string::npos);
  // Nothing keeps moving after the device vanished.
  EXPECT_TRUE(hub.poll(3 * kSec).empty());
}

TEST(Hub, PowerMateEvemuAndGpioReplays) {
  InputHub hub;
  hub.load_bindings(test::shipped_bindings("powermate.toml"));
  hub.load_bindings(test::shipped_bindings("gpio_knobs.toml"));
  hub.add_replay(test::fixture("powermate.evemu"));
  hub.add_replay(test::fixture("gpio_encoder.edges"));
  auto events = run(hub, 0, 6 * kSec);
  // PowerMate: +5 -2 counts, one every 0.5 s (slow: no acceleration), 0.5 mm per count.
  // GPIO focus knob (acceleration 0.1): detents at 12 ms (+1, gain 1), 28 ms (+1, 62.5 detents/s: gain
  // 7.25) and 40 ms (-1: a reversal restarts at gain 1), 1 mm each.
  double focus = total(events, "focus_distance", ControlChange::Relative);
  EXPECT_NEAR(focus, 1.5 + (1.0 + 7.25 - 1.0), 1e-9);
  EXPECT_EQ(total(events, "focus.lock", ControlChange::Trigger), 1.0);
  auto st = hub.device_status();
  EXPECT_EQ(status_of(st, "PowerMate").state, DeviceState::Ended);
  EXPECT_EQ(status_of(st, "focus knob").state, DeviceState::Ended);
}

TEST(Hub, GpioReplayExactDetents) {
  InputHub hub;
  hub.load_bindings_text(
      "[[device]]\nname = \"focus knob\"\ndriver = \"gpio-encoder\"\n[device.gpio]\nchip = \"gpiochip0\"\na = 1\nb = 2\n"
      "[[device.bind]]\ninput = \"rotate\"\ncontrol = \"focus_distance\"\nsensitivity = 1\n",
      "inline.toml");
  hub.add_replay(test::fixture("gpio_encoder.edges"));
  auto events = run(hub, 0, kSec);
  EXPECT_EQ(total(events, "focus_distance", ControlChange::Relative), 1.0);  // +2 - 1, bounce rejected
}

TEST(Hub, ReplayWithoutMatchingDeviceOrBadFileThrows) {
  InputHub hub;
  hub.load_bindings(test::shipped_bindings("shuttle.toml"));
  EXPECT_THROW(hub.add_replay(test::fixture("spacenavigator.hid")), InputError);
  EXPECT_THROW(hub.add_replay(test::fixture("does_not_exist.hid")), InputError);
  EXPECT_TRUE(hub.device_status().empty());
}

TEST(Hub, FloodOfTenThousandReportsIsCoalescedAndBounded) {
  // 10,000 ShuttleXpress reports in one second (jog +1 each, button 3 toggling every 10th report),
  // all arriving before a single poll.
  std::string path = ::testing::TempDir() + "flood.hid";
  {
    std::ofstream out(path);
    out << hid_recording_header({3, 0x0b33, 0x0020, "Contour Design ShuttleXpress", ""}, {0x05, 0x0c, 0x09, 0x01, 0xa1, 0x01, 0xc0});
    for (int i = 0; i <= 10000; ++i) {
      std::uint8_t button = (i / 10) % 2 ? 0x40 : 0x00;  // button 3 = bit 6
      std::uint8_t r[5] = {0, std::uint8_t(i & 0xff), 0, button, 0};
      out << hid_recording_event(std::int64_t(i) * 100'000, r, 5);
    }
  }
  InputHubOptions options;
  options.queue_capacity = 256;
  InputHub hub(options);
  hub.load_bindings(test::shipped_bindings("shuttle.toml"));
  hub.add_replay(path);
  hub.poll(0);
  std::vector<ControlEvent> events = hub.poll(2 * kSec);
  // At most one relative event per control, and the jog sum is exact despite the bounded queue.
  int blur_events = 0;
  for (auto& e : events) blur_events += e.control == "material.blur";
  EXPECT_EQ(blur_events, 1);
  EXPECT_EQ(total(events, "material.blur", ControlChange::Relative), 10000.0);
  EXPECT_EQ(total(events, "browser.move", ControlChange::Relative), 10000.0);  // the jog's second binding
  // Per control: the jog's two relative events, button 3's triggers of its two controls, the ring.
  EXPECT_LE(events.size(), std::size_t(2 + 2 * kMaxTriggersPerControl + 2));
  InputHubCounters c = hub.counters();
  EXPECT_LE(c.queue.high_water, 256u);
  EXPECT_EQ(c.queue.capacity, 256u);
  // Every event was either queued, merged into a queued one, or dropped (buttons only) - and counted.
  EXPECT_GT(c.queue.merged, 0u);
  EXPECT_GT(c.queue.dropped, 0u);
  EXPECT_EQ(c.queue.pushed, 10000u + 1000u + 1u);  // jog deltas + button changes + initial ring event
  EXPECT_EQ(total(events, "focus.pick", ControlChange::Trigger), double(kMaxTriggersPerControl));
  std::remove(path.c_str());
}

TEST(Hub, VirtualDeviceFloodFromAnotherThread) {
  InputHubOptions options;
  options.queue_capacity = 64;
  InputHub hub(options);
  hub.load_bindings(test::shipped_bindings("shuttle.toml"));
  std::uint32_t id = hub.add_virtual_device("shuttle");
  std::thread producer([&] {
    for (int i = 0; i < 10000; ++i) hub.push(id, {{0, "jog", InputKind::Relative, 1.0, 0, 0, i}});
  });
  double blur = 0;
  std::size_t max_per_poll = 0;
  for (int frame = 0; frame < 100000 && blur < 10000; ++frame) {
    auto events = hub.poll(std::int64_t(frame) * kSec / 60);
    max_per_poll = std::max(max_per_poll, events.size());
    blur += total(events, "material.blur", ControlChange::Relative);
    if (frame % 64 == 0) std::this_thread::yield();
  }
  producer.join();
  blur += total(hub.poll(kSec * 100000), "material.blur", ControlChange::Relative);
  EXPECT_EQ(blur, 10000.0);          // nothing lost: relative events merge
  EXPECT_LE(max_per_poll, 2u);       // one event per bound control (blur, browser.move) however fast the producer is
  EXPECT_LE(hub.counters().queue.high_water, 64u);
  EXPECT_EQ(hub.counters().queue.dropped, 0u);
  EXPECT_THROW(hub.add_virtual_device("no such device"), InputError);
}
