#include <gtest/gtest.h>

#include "app/kiosk/sample_window.h"

namespace fdvr {
namespace {

TEST(SampleWindow, KeepsEverySampleUntilFull) {
  SampleWindow w(4);
  EXPECT_TRUE(w.values().empty());
  w.add(1), w.add(2), w.add(3);
  EXPECT_EQ(w.values(), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(w.total(), 3u);
}

TEST(SampleWindow, KeepsTheMostRecentInOrderOnceFull) {
  SampleWindow w(4);
  for (int i = 1; i <= 10; ++i) w.add(i);
  EXPECT_EQ(w.values(), (std::vector<double>{7, 8, 9, 10}));
  EXPECT_EQ(w.total(), 10u);
  EXPECT_EQ(w.capacity(), 4u);
}

TEST(SampleWindow, ZeroCapacityStillHoldsTheLatest) {
  SampleWindow w(0);
  w.add(5), w.add(6);
  EXPECT_EQ(w.values(), (std::vector<double>{6}));
}

}  // namespace
}  // namespace fdvr
