#include <gtest/gtest.h>

#include <random>

#include "input/gpio/debouncer.h"
#include "input/gpio/gpio_device.h"
#include "input/gpio/quadrature.h"

using namespace fdvr;

namespace {
// Drives the encoder through one detent in the table's +1 direction (11 -> 10 -> 00 -> 01 -> 11), or -1.
int detent(QuadratureDecoder& q, int direction, bool bounce) {
  int sum = 0;
  if (direction > 0) {
    sum += q.edge(1, 0);
    if (bounce) { sum += q.edge(1, 1); sum += q.edge(1, 0); }
    sum += q.edge(0, 0);
    sum += q.edge(1, 1);
    sum += q.edge(0, 1);
    if (bounce) { sum += q.edge(0, 0); sum += q.edge(0, 1); }
  } else {
    sum += q.edge(0, 0);
    if (bounce) { sum += q.edge(0, 1); sum += q.edge(0, 0); }
    sum += q.edge(1, 0);
    sum += q.edge(0, 1);
    sum += q.edge(1, 1);
    if (bounce) { sum += q.edge(1, 0); sum += q.edge(1, 1); }
  }
  return sum;
}
}  // namespace

TEST(Quadrature, CleanDetentsBothWays) {
  QuadratureDecoder q;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(detent(q, +1, false), 1);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(detent(q, -1, false), -1);
  EXPECT_EQ(q.invalid_transitions(), 0u);
}

TEST(Quadrature, BounceNeitherAddsNorLoses) {
  QuadratureDecoder q;
  int total = 0;
  for (int i = 0; i < 25; ++i) total += detent(q, +1, true);
  EXPECT_EQ(total, 25);
  for (int i = 0; i < 40; ++i) total += detent(q, -1, true);
  EXPECT_EQ(total, -15);
}

TEST(Quadrature, ReversalMidDetentCountsNothing) {
  QuadratureDecoder q;
  // Half way through a detent and back: 11 -> 10 -> 00 -> 10 -> 11.
  int sum = q.edge(1, 0) + q.edge(0, 0) + q.edge(0, 1) + q.edge(1, 1);
  EXPECT_EQ(sum, 0);
  // Three quarters and back.
  sum = q.edge(1, 0) + q.edge(0, 0) + q.edge(1, 1) + q.edge(1, 0) + q.edge(0, 1) + q.edge(1, 1);
  EXPECT_EQ(sum, 0);
  EXPECT_EQ(detent(q, +1, false), 1);
}

TEST(Quadrature, InvalidTransitionResynchronises) {
  QuadratureDecoder q;
  // Three quarters of a detent (11 -> 10 -> 00 -> 01), then a sample where both lines changed (01 -> 10):
  // an edge was lost, so the partial detent must not be completed by the final step to rest.
  EXPECT_EQ(q.sample(1, 0) + q.sample(0, 0) + q.sample(0, 1), 0);
  EXPECT_EQ(q.sample(1, 0), 0);
  EXPECT_EQ(q.invalid_transitions(), 1u);
  EXPECT_EQ(q.sample(1, 1), 0);  // 10 -> 11 is -1 from a cleared accumulator: no detent
  // Afterwards counting is exact again.
  EXPECT_EQ(detent(q, +1, false), 1);
  EXPECT_EQ(detent(q, -1, true), -1);
  // A sample that jumps straight from rest to the opposite state (11 -> 00) counts nothing either.
  EXPECT_EQ(q.sample(0, 0), 0);
  EXPECT_EQ(q.invalid_transitions(), 2u);
  EXPECT_EQ(q.sample(0, 1) + q.sample(1, 1), 0);
}

TEST(Quadrature, InvertAndHalfStep) {
  QuadratureOptions inv;
  inv.invert = true;
  QuadratureDecoder q(inv);
  EXPECT_EQ(detent(q, +1, false), -1);
  QuadratureOptions half;
  half.transitions_per_detent = 2;
  QuadratureDecoder h(half);
  EXPECT_EQ(detent(h, +1, false), 2);  // rests at 00 and 11: two detents per full cycle
  QuadratureOptions quarter;
  quarter.transitions_per_detent = 1;
  QuadratureDecoder qq(quarter);
  EXPECT_EQ(detent(qq, -1, true), -4);
}

TEST(Quadrature, RandomBounceOnOneLineAtATimeIsExact) {
  std::mt19937 rng(7);
  QuadratureDecoder q;
  int expected = 0, total = 0;
  for (int i = 0; i < 500; ++i) {
    int dir = rng() % 2 ? 1 : -1;
    expected += dir;
    total += detent(q, dir, rng() % 3 == 0);
  }
  EXPECT_EQ(total, expected);
  EXPECT_EQ(q.invalid_transitions(), 0u);
}

TEST(Debouncer, BounceSwallowedPressAndReleaseKept) {
  Debouncer d(10'000'000);  // 10 ms
  std::vector<DebouncedChange> out;
  const std::int64_t ms = 1'000'000;
  d.edge(1, 100 * ms, out);     // press: accepted at once
  d.edge(0, 101 * ms, out);     // bounce
  d.edge(1, 102 * ms, out);
  d.edge(0, 103 * ms, out);
  d.edge(1, 104 * ms, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].level, 1);
  EXPECT_EQ(out[0].time_ns, 100 * ms);
  d.advance(200 * ms, out);
  EXPECT_EQ(out.size(), 1u);    // settled pressed: nothing more
  d.edge(0, 300 * ms, out);     // release with bounce
  d.edge(1, 301 * ms, out);
  d.edge(0, 302 * ms, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].level, 0);
  EXPECT_EQ(d.suppressed_edges(), 6u);
}

TEST(Debouncer, TapShorterThanHoldoffIsNotLost) {
  Debouncer d(10'000'000);
  std::vector<DebouncedChange> out;
  d.edge(1, 0, out);
  d.edge(0, 3'000'000, out);  // released within the hold-off
  ASSERT_EQ(out.size(), 1u);
  d.advance(10'000'000, out);  // hold-off over: the release is accepted
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].level, 0);
  EXPECT_EQ(out[1].time_ns, 10'000'000);
  EXPECT_EQ(d.level(), 0);
}

TEST(GpioDevice, ActiveLowButtonAndEncoder) {
  GpioConfig button;
  button.encoder = false;
  button.active_low = true;
  button.debounce_ns = 5'000'000;
  GpioDeviceDecoder b(button, {1});  // idle high
  std::vector<DeviceEvent> ev;
  b.edge(0, 0, 1'000'000, ev);     // pulled low = pressed
  b.edge(0, 1, 2'000'000, ev);     // bounce
  b.edge(0, 0, 3'000'000, ev);
  b.advance(20'000'000, ev);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "press");
  EXPECT_EQ(ev[0].value, 1);
  GpioConfig enc;
  GpioDeviceDecoder e(enc, {1, 1});
  ev.clear();
  e.edge(1, 0, 1, ev);
  e.edge(0, 0, 2, ev);
  e.edge(1, 1, 3, ev);
  e.edge(0, 1, 4, ev);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].input, "rotate");
  EXPECT_EQ(ev[0].value, 1);
  EXPECT_EQ(ev[0].time_ns, 4);
}
