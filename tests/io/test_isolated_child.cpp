// The child process that isolates GDCM (platform/os/isolated_child.h): messages arrive in order, and every way a
// decoder can fail on a hostile file (abort, segfault, endless loop, huge allocation, exception) ends the child
// with an outcome that says so, while this process goes on.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <vector>

#include "platform/os/isolated_child.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;

ChildOutcome run_quietly(const std::function<void(ChildChannel&)>& work, IsolationLimits limits = {}) {
  return run_isolated(work, [](char, std::string_view) {}, limits);
}

TEST(IsolatedChild, MessagesArriveInOrderWithTheirPayloads) {
  std::vector<std::pair<char, std::string>> got;
  const ChildOutcome out = run_isolated(
      [](ChildChannel& c) {
        c.send('a', "first");
        std::vector<float> big(300000, 1.5f);  // more than a pipe holds: the parent must read while it writes
        c.send('b', Bytes().put(std::uint32_t(7)).put_array(big.data(), big.size()).put_string("end").view());
        c.send('c');
      },
      [&](char kind, std::string_view payload) { got.push_back({kind, std::string(payload)}); });
  EXPECT_TRUE(out.finished);
  EXPECT_TRUE(out.error.empty());
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], (std::pair<char, std::string>{'a', "first"}));
  BytesReader in(got[1].second);
  EXPECT_EQ(in.get<std::uint32_t>(), 7u);
  const std::vector<float> big = in.get_array<float>();
  ASSERT_EQ(big.size(), 300000u);
  EXPECT_EQ(big.front(), 1.5f);
  EXPECT_EQ(big.back(), 1.5f);
  EXPECT_EQ(in.get_string(), "end");
  EXPECT_EQ(got[2].first, 'c');
  EXPECT_TRUE(got[2].second.empty());
}

TEST(IsolatedChild, AnAbortEndsOnlyTheChild) {
  const ChildOutcome out = run_quietly([](ChildChannel&) { std::abort(); });
  EXPECT_FALSE(out.finished);
  EXPECT_THAT(out.death, HasSubstr("signal " + std::to_string(SIGABRT)));
}

TEST(IsolatedChild, ASegfaultEndsOnlyTheChild) {
  const ChildOutcome out = run_quietly([](ChildChannel&) { raise(SIGSEGV); });
  EXPECT_FALSE(out.finished);
  EXPECT_THAT(out.death, HasSubstr("signal " + std::to_string(SIGSEGV)));
}

TEST(IsolatedChild, AnExceptionIsReportedWithItsMessage) {
  const ChildOutcome out = run_quietly([](ChildChannel&) { throw std::runtime_error("bad slice 7"); });
  EXPECT_FALSE(out.finished);
  EXPECT_EQ(out.error, "bad slice 7");
}

TEST(IsolatedChild, AChildThatStopsMakingProgressIsKilled) {
  IsolationLimits limits;
  limits.idle_timeout_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ChildOutcome out = run_quietly(
      [](ChildChannel& c) {
        c.send('x');
        for (;;) pause();
      },
      limits);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(out.finished);
  EXPECT_THAT(out.death, HasSubstr("no progress"));
  EXPECT_LT(s, 10.0);
}

TEST(IsolatedChild, AnAllocationBeyondTheLimitFailsInTheChild) {
  IsolationLimits limits;
  limits.extra_address_space = std::size_t(256) << 20;
  const ChildOutcome out = run_quietly(
      [](ChildChannel&) {
        try {
          std::vector<char> huge(std::size_t(4) << 30);  // what a corrupt 4 GB element length asks for
          huge[huge.size() / 2] = 1;
        } catch (const std::bad_alloc&) {
          throw std::runtime_error("out of memory, as limited");
        }
      },
      limits);
  // Under AddressSanitizer a failed allocation aborts instead of throwing; either way the child alone ends.
  EXPECT_FALSE(out.finished);
  if (out.death.empty()) {
    EXPECT_EQ(out.error, "out of memory, as limited");
  }
}

TEST(IsolatedChild, AnErrorInTheParentsHandlerKillsTheChildAndPropagates) {
  EXPECT_THROW(run_isolated(
                   [](ChildChannel& c) {
                     c.send('x');
                     for (;;) pause();
                   },
                   [](char, std::string_view) { throw std::logic_error("parent gives up"); }),
               std::logic_error);
}

}  // namespace
}  // namespace fdvr
