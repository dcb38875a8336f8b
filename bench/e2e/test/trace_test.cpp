#include "bench/e2e/trace.hpp"

#include <gtest/gtest.h>

namespace tp::bench {
namespace {

std::vector<Received> At(std::initializer_list<double> times) {
  std::vector<Received> v;
  for (double t : times) v.push_back({t, {}});
  return v;
}

TEST(NextAfter, IsStrictlyLater) {
  const auto v = At({1.0, 2.0, 3.0});
  EXPECT_EQ(NextAfter(v, 0.5), 0u);
  EXPECT_EQ(NextAfter(v, 2.0), 2u);
  EXPECT_EQ(NextAfter(v, 3.5), 3u);
}

TEST(HopLatency, NextOutputAndLatestInputOfAPeriodicProcess) {
  // Inputs at 0, 1.0, 2.0 ms; the process publishes at 0.3, 1.3, 2.3 ms.
  const auto in = At({0.0, 0.001, 0.002});
  const auto out = At({0.0003, 0.0013, 0.0023});
  const Samples next = NextOutputLatency(in, out, 0, 1, 0.01);
  ASSERT_EQ(next.latency_s.size(), 3u);
  for (double l : next.latency_s) EXPECT_NEAR(l, 0.0003, 1e-12);
  const Samples latest = LatestInputLatency(in, out, 0, 1);
  ASSERT_EQ(latest.latency_s.size(), 3u);
  for (double l : latest.latency_s) EXPECT_NEAR(l, 0.0003, 1e-12);
  // An input with no output within max_wait is unmatched; an output before any input too.
  EXPECT_EQ(NextOutputLatency(At({0.01}), out, 0, 1, 0.001).unmatched, 1);
  EXPECT_EQ(LatestInputLatency(At({0.01}), out, 0, 1).unmatched, 3);
}

TEST(RenderedLatency, MatchesTheStateThatRendersTheNegatedForce) {
  std::vector<Received> wrench{{1.0, {1, 2, 3}}, {2.0, {1, 2, 3}}, {3.0, {4, 5, 6}}};
  // The state right after 1.0 still renders an older wrench; the one at 1.7 renders -(1, 2, 3).
  std::vector<Received> state{{1.2, {0, 0, 0}}, {1.7, {-1, -2, -3}}, {3.4, {-4, -5, -6}}};
  const Samples s = RenderedLatency(wrench, state, 0, 10, 1.0);
  ASSERT_EQ(s.latency_s.size(), 2u);
  EXPECT_NEAR(s.latency_s[0], 0.7, 1e-12);
  EXPECT_NEAR(s.latency_s[1], 0.4, 1e-12);
  EXPECT_EQ(s.ambiguous, 1);  // the repeated (1, 2, 3) at 2.0
  EXPECT_EQ(RenderedLatency(wrench, state, 0, 10, 0.5).unmatched, 1);  // 0.7 > 0.5
}

TEST(ChainLatency, ForwardReturnAndRoundTripFollowTheHops) {
  ChainRecord r;
  r.sensor = At({0.0});
  r.state = {{0.1, {}}, {0.6, {-7, 0, 0}}};
  r.command = At({0.2});
  r.remote = At({0.3});
  r.wrench = {{0.4, {7, 0, 0}}};
  const Samples a = ForwardLatency(r, 0, 0.05, 1.0);
  ASSERT_EQ(a.latency_s.size(), 1u);
  EXPECT_NEAR(a.latency_s[0], 0.3, 1e-12);
  const Samples b = ReturnLatency(r, 0, 1, 1.0);
  ASSERT_EQ(b.latency_s.size(), 1u);
  EXPECT_NEAR(b.latency_s[0], 0.3, 1e-12);  // 0.3 -> wrench 0.4 -> rendered at 0.6
  const Samples rt = RoundTripLatency(r, 0, 0.05, 1.0);
  ASSERT_EQ(rt.latency_s.size(), 1u);
  EXPECT_NEAR(rt.latency_s[0], 0.6, 1e-12);
  EXPECT_EQ(RoundTripLatency(r, 0, 0.05, 0.15).unmatched, 1);  // 0.6 - 0.4 > max_wait
}

}  // namespace
}  // namespace tp::bench
