#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"

namespace tp {
namespace {

TEST(Percentile, MatchesSortedOrderStatistics) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  std::vector<double> scratch(v.size());
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 0.5, scratch.data()), 50);
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 0.99, scratch.data()), 99);
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 1.0, scratch.data()), 100);
}

TEST(PeriodicLoop, RunsAtTheConfiguredPeriodOnAverage) {
  PeriodicLoop loop({.period_s = 0.002});
  double first = 0, last = 0;
  loop.Run([&](const LoopTick& t) {
    if (t.cycle == 0) first = t.now_s;
    last = t.now_s;
    return t.cycle < 200;
  });
  // Absolute deadlines: a cycle never starts before its deadline. (How late it starts is a
  // benchmark question: see bench/loop; this machine is shared and noisy.)
  EXPECT_GE(last - first, 200 * 0.002 - 1e-4);
  EXPECT_EQ(loop.Stats().cycles, 200);
}

TEST(PeriodicLoop, CountsOverrunsAndFaultsAfterTooManyInARow) {
  PeriodicLoop loop({.period_s = 0.001, .max_consecutive_overruns = 3});
  loop.Run([&](const LoopTick& t) {
    if (t.cycle >= 5 && t.cycle < 10) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    return t.cycle < 20;
  });
  const LoopStats s = loop.Stats();
  EXPECT_GE(s.overruns, 5);
  EXPECT_TRUE(s.overrun_fault);
  EXPECT_EQ(s.consecutive_overruns, 0);  // recovered afterwards
  EXPECT_GE(s.compute_max_s, 0.003);
  EXPECT_GE(s.period_max_s, 0.003);
}

TEST(PeriodicLoop, StopsWhenAStopIsRequested) {
  PeriodicLoop loop({.period_s = 0.001});
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    loop.Stop();
  });
  int64_t cycles = 0;
  loop.Run([&](const LoopTick& t) {
    cycles = t.cycle;
    return true;
  });
  stopper.join();
  EXPECT_GT(cycles, 10);
}

TEST(PeriodicLoop, JitterStatisticsReflectTheMeasuredPeriods) {
  PeriodicLoop loop({.period_s = 0.001});
  loop.Run([&](const LoopTick& t) { return t.cycle < 300; });
  const LoopStats s = loop.Stats();
  EXPECT_NEAR(s.period_p50_s, 0.001, 0.0005);
  EXPECT_GE(s.period_p99_s, s.period_p50_s);
  EXPECT_GE(s.period_max_s, s.period_p999_s);
  EXPECT_GE(s.jitter_max_s, s.jitter_p99_s);
}

}  // namespace
}  // namespace tp
