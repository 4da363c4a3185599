// "auto" empty-space skipping (app/kiosk/skip_choice.h) on a synthetic machine whose frame times are known: it
// settles on the faster way, follows a change of balance through its probes, ignores the untimed first frame of each
// way, compares frames of different sizes by time per unit of work, and keeps one choice per kind of frame.
#include <gtest/gtest.h>

#include <limits>

#include "app/kiosk/skip_choice.h"

namespace fdvr {
namespace {

// Runs `frames` frames of `key` on a machine where a frame costs on/off ms per unit of work; returns how many of
// them skipped.
int run(SkipChoice& c, const std::string& key, int frames, double on, double off, double work = 1.0) {
  int skipped = 0;
  for (int i = 0; i < frames; ++i) {
    const bool s = c.next(key);
    skipped += s;
    c.report(key, s, (s ? on : off) * work, work);
  }
  return skipped;
}

TEST(SkipChoice, SettlesOnTheFasterWayAfterTimingBoth) {
  for (bool skipping_faster : {true, false}) {
    SkipChoice c(100);
    const double on = skipping_faster ? 1.6 : 2.0, off = skipping_faster ? 2.0 : 1.6;
    const int skipped = run(c, "k", 400, on, off);
    EXPECT_EQ(c.preferred("k"), skipping_faster);
    // Three frames each way to start (one untimed), then one probe of the slower way per 100 frames.
    const int slower_frames = skipping_faster ? 400 - skipped : skipped;
    EXPECT_GE(slower_frames, 3 + 2);
    EXPECT_LE(slower_frames, 3 + 400 / 100 + 1);
    EXPECT_DOUBLE_EQ(c.estimate("k", true), on);
    EXPECT_DOUBLE_EQ(c.estimate("k", false), off);
  }
}

TEST(SkipChoice, FollowsAViewThatTurnsTheBalance) {
  SkipChoice c(50);
  run(c, "k", 200, 1.0, 1.5);
  ASSERT_TRUE(c.preferred("k"));
  // Now skipping costs more than it saves (say, the view turned the dense part towards the camera): within a few
  // probes the choice follows, and from then on the faster way runs except for probes.
  int frames = 0;
  while (c.preferred("k") && frames < 1000) frames += 1, run(c, "k", 1, 2.0, 1.5);
  EXPECT_LT(frames, 50 * 6) << "took " << frames << " frames to notice";
  const int skipped = run(c, "k", 200, 2.0, 1.5);
  EXPECT_LE(skipped, 200 / 50 + 1);
}

TEST(SkipChoice, TheFirstFrameOfEachWayIsNotTimed) {
  // A TF change builds the bricks inside the first skipping frame: 100x slower once. It must not count.
  SkipChoice c(100);
  bool first_on = true;
  for (int i = 0; i < 40; ++i) {
    const bool s = c.next("k");
    double ms = s ? 1.0 : 1.3;
    if (s && first_on) ms = 100.0, first_on = false;
    c.report("k", s, ms, 1.0);
  }
  EXPECT_TRUE(c.preferred("k"));
  EXPECT_DOUBLE_EQ(c.estimate("k", true), 1.0);
}

TEST(SkipChoice, FramesOfDifferentSizeCompareByTimePerUnitOfWork) {
  // Skipping's frames happen to be the larger ones (1.4x the work) and so take longer in all, yet per unit of work
  // skipping is the cheaper way.
  SkipChoice c(100);
  for (int i = 0; i < 60; ++i) {
    const bool s = c.next("k");
    const double work = s ? 1.4 : 1.0;
    c.report("k", s, (s ? 1.0 : 1.2) * work, work);
  }
  EXPECT_TRUE(c.preferred("k"));
}

TEST(SkipChoice, EachKindOfFrameKeepsItsOwnChoiceAndTheLeastRecentlyUsedIsForgotten) {
  SkipChoice c(100, 0.25, 2);
  run(c, "small", 30, 2.0, 1.6);
  run(c, "large", 30, 4.7, 5.4);
  EXPECT_FALSE(c.preferred("small"));
  EXPECT_TRUE(c.preferred("large"));
  run(c, "small", 1, 2.0, 1.6);  // "large" is now the least recently used
  run(c, "other", 1, 1.0, 1.0);
  EXPECT_LT(c.estimate("large", true), 0.0) << "forgotten";
  EXPECT_GT(c.estimate("small", false), 0.0) << "kept";
}

TEST(SkipChoice, NonsenseTimesAreIgnored) {
  SkipChoice c(100);
  run(c, "k", 20, 1.0, 2.0);
  c.report("k", false, -1.0, 1.0);
  c.report("k", false, 1.0, 0.0);
  c.report("k", false, std::numeric_limits<double>::quiet_NaN(), 1.0);
  EXPECT_DOUBLE_EQ(c.estimate("k", false), 2.0);
  EXPECT_TRUE(c.preferred("k"));
}

}  // namespace
}  // namespace fdvr
