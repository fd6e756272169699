// ThreadPicker against synthetic machines whose speed per thread count is
// known: it must spend almost all steps on the faster count, follow a change
// of load, and cost little when the other count is much slower.
#include "dem/thread_picker.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

namespace cvd::dem {
namespace {

// Runs `total` steps through the picker on a machine where a step takes
// seconds_per_step(threads, steps done) seconds; returns the time taken.
double drive(ThreadPicker& picker, std::int64_t total,
             const std::function<double(int, std::int64_t)>& seconds_per_step) {
  double elapsed = 0;
  std::int64_t done = 0;
  while (done < total) {
    // The protocol asks for chunks of 1000 steps (its check interval).
    std::int64_t chunk = std::min<std::int64_t>(1000, total - done);
    while (chunk > 0) {
      const ThreadPicker::Slice s = picker.next(chunk);
      const double t = seconds_per_step(s.threads, done) * static_cast<double>(s.steps);
      picker.record(s.threads, s.steps, t);
      elapsed += t;
      done += s.steps;
      chunk -= s.steps;
    }
  }
  return elapsed;
}

TEST(ThreadPicker, RunsTheFasterCountOnAQuietMachine) {
  // Two threads 1.8x faster; the picker starts on one (small box).
  ThreadPicker picker(2, 1372, 1);
  const double t = drive(picker, 200000, [](int threads, std::int64_t) { return threads == 2 ? 1.0 : 1.8; });
  const double on_two = static_cast<double>(picker.steps_on(2)) / 200000.0;
  std::printf("[ measured ] 2 threads 1.8x faster: %.1f %% of steps on 2, time %.3g of the best\n", 100 * on_two,
              t / 200000.0);
  EXPECT_GT(on_two, 0.9);
  EXPECT_LT(t / 200000.0, 1.06);
}

TEST(ThreadPicker, AvoidsBarriersOnALoadedMachine) {
  // Two threads 17x slower (a barrier waits for a descheduled thread): the
  // re-measurements must cost only a few per cent.
  ThreadPicker picker(2, 1372, 2);
  const double t = drive(picker, 200000, [](int threads, std::int64_t) { return threads == 2 ? 17.0 : 1.0; });
  std::printf("[ measured ] 2 threads 17x slower: %lld steps on 2, time %.3g of the best\n",
              static_cast<long long>(picker.steps_on(2)), t / 200000.0);
  EXPECT_LT(t / 200000.0, 1.15);
}

TEST(ThreadPicker, FollowsAChangeOfLoad) {
  // Loaded for the first half (two threads 5x slower), quiet after (two
  // threads 1.9x faster): most of the second half runs on two.
  ThreadPicker picker(2, 5488, 2);
  const std::int64_t half = 100000;
  drive(picker, half, [](int threads, std::int64_t) { return threads == 2 ? 5.0 : 1.0; });
  const std::int64_t two_in_first = picker.steps_on(2);
  drive(picker, half, [](int threads, std::int64_t) { return threads == 2 ? 1.0 : 1.9; });
  const double two_in_second = static_cast<double>(picker.steps_on(2) - two_in_first) / static_cast<double>(half);
  std::printf("[ measured ] load change: %.1f %% on 2 threads while loaded, %.1f %% after\n",
              100.0 * static_cast<double>(two_in_first) / static_cast<double>(half), 100 * two_in_second);
  EXPECT_LT(two_in_first, half / 10);
  EXPECT_GT(two_in_second, 0.85);
}

TEST(ThreadPicker, OneCoreOrAFixedCountNeverSwitches) {
  ThreadPicker picker(1, 1000, 1);
  for (int k = 0; k < 10; ++k) {
    const ThreadPicker::Slice s = picker.next(500);
    EXPECT_EQ(s.threads, 1);
    EXPECT_EQ(s.steps, 500);
    picker.record(s.threads, s.steps, 1.0);
  }
  EXPECT_EQ(picker.steps_on(1), 5000);
  // A box too small to split stays on one thread whatever it is offered.
  ThreadPicker tiny(2, 72, 2);
  const ThreadPicker::Slice s = tiny.next(1000);
  EXPECT_EQ(s.threads, 1);
  EXPECT_EQ(tiny.most(), 1);
}

}  // namespace
}  // namespace cvd::dem
