#include <gtest/gtest.h>

#include "app/kiosk/script.h"
#include "platform/error.h"

namespace fdvr {
namespace {

TEST(Script, ParsesTimesChangesAndComments) {
  Script s = parse_script(
      "# a comment\n"
      "\n"
      "0 aperture set 12   # trailing comment\n"
      "+250 focus_distance add -5.5\n"
      "converged snapshot trigger\n"
      "1000 focus.sweep hold 1\n",
      "t.script");
  ASSERT_EQ(s.lines.size(), 4u);
  EXPECT_EQ(s.lines[0].event.control, "aperture");
  EXPECT_EQ(s.lines[0].event.change, ControlChange::Absolute);
  EXPECT_EQ(s.lines[0].event.value, 12);
  EXPECT_EQ(s.lines[1].time_ms, 250);
  EXPECT_EQ(s.lines[1].event.change, ControlChange::Relative);
  EXPECT_EQ(s.lines[1].event.value, -5.5);
  EXPECT_TRUE(s.lines[2].after_converged);
  EXPECT_EQ(s.lines[2].event.change, ControlChange::Trigger);
  EXPECT_EQ(s.lines[3].time_ms, 1000);
  EXPECT_EQ(s.lines[3].event.change, ControlChange::Hold);
  EXPECT_EQ(s.lines[3].line, 6);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_script(text, "bad.script", [](const std::string& n) { return n != "nope"; });
    FAIL() << "no error for: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Script, ErrorsNameFileLineAndProblem) {
  expect_error("0 aperture\n", "bad.script:1");
  expect_error("0 aperture set\n", "needs one VALUE");
  expect_error("0 snapshot trigger 3\n", "takes no value");
  expect_error("0 aperture twist 3\n", "change \"twist\"");
  expect_error("x aperture set 3\n", "time \"x\"");
  expect_error("500 aperture set 1\n100 aperture set 2\n", "bad.script:2: time 100 is earlier");
  expect_error("0 aperture set abc\n", "not a number");
  expect_error("0 nope set 1\n", "unknown control \"nope\"");
}

TEST(ScriptPlayer, PlaysOnTimeAndWaitsForConvergence) {
  Script s = parse_script("0 aperture set 1\n100 aperture set 2\nconverged snapshot trigger\n+50 aperture set 3\n", "p");
  const std::int64_t ms = 1000000, t0 = 1000 * ms;
  ScriptPlayer p(s, t0);
  EXPECT_EQ(p.poll(t0, false).size(), 1u);
  EXPECT_TRUE(p.poll(t0 + 99 * ms, false).empty());
  EXPECT_EQ(p.ns_until_next(t0 + 99 * ms), 1 * ms);
  auto late = p.poll(t0 + 130 * ms, false);  // polled 30 ms late (a frame was being rendered)
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].time_ns, t0 + 100 * ms) << "stamped when due, so the wait counts as latency";
  EXPECT_TRUE(p.poll(t0 + 5000 * ms, false).empty());  // not converged: waits however long it takes
  auto e = p.poll(t0 + 6000 * ms, true);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].control, "snapshot");
  EXPECT_EQ(e[0].time_ns, t0 + 6000 * ms);
  EXPECT_TRUE(p.poll(t0 + 6049 * ms, true).empty());  // +50 counts from the converged line
  EXPECT_EQ(p.poll(t0 + 6050 * ms, true).size(), 1u);
  EXPECT_TRUE(p.finished());
}

}  // namespace
}  // namespace fdvr
