#include "bench/messaging/latency.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tp::bench {
namespace {

TEST(MatchArrivals, SubtractsSendFromArrivalTimePerSeq) {
  const std::vector<double> sent{10.0, 10.001, 10.002, 10.003};
  // Out of order arrivals; latencies 30, 10, 20, 40 us.
  const std::vector<Arrival> arrivals{{0, 2, 10.00202}, {0, 0, 10.00003}, {0, 1, 10.00101},
                                      {0, 3, 10.00304}};
  const StreamResult r = MatchArrivals(sent, arrivals);
  EXPECT_EQ(r.sent, 4);
  EXPECT_EQ(r.received, 4);
  EXPECT_EQ(r.lost, 0);
  EXPECT_NEAR(r.latency_s.min, 10e-6, 1e-9);
  EXPECT_NEAR(r.latency_s.p50, 20e-6, 1e-9);
  EXPECT_NEAR(r.latency_s.max, 40e-6, 1e-9);
}

TEST(MatchArrivals, CountsLostDuplicateAndUnexpectedMessages) {
  const std::vector<double> sent{1.0, 2.0, 3.0, 4.0, 5.0};
  const std::vector<Arrival> arrivals{{0, 0, 1.1}, {0, 0, 1.2}, {0, 3, 4.1}, {0, 9, 9.0},
                                      {0, -1, 0.0}};
  const StreamResult r = MatchArrivals(sent, arrivals);
  EXPECT_EQ(r.sent, 5);
  EXPECT_EQ(r.received, 2);
  EXPECT_EQ(r.lost, 3);
  EXPECT_EQ(r.duplicates, 1);
  EXPECT_EQ(r.unexpected, 2);
  EXPECT_NEAR(r.latency_s.max, 0.1, 1e-12);  // the duplicate's later time is not used
}

TEST(MatchArrivals, IgnoresWarmUpAndRefusedMessages) {
  const std::vector<double> sent{NAN, NAN, 3.0, NAN, 5.0};
  const std::vector<Arrival> arrivals{{0, 0, 1.5}, {0, 1, 2.5}, {0, 2, 3.25}, {0, 3, 4.5}};
  const StreamResult r = MatchArrivals(sent, arrivals);
  EXPECT_EQ(r.sent, 2);
  EXPECT_EQ(r.received, 1);
  EXPECT_EQ(r.lost, 1);
  EXPECT_EQ(r.unexpected, 0);
  EXPECT_NEAR(r.latency_s.p50, 0.25, 1e-12);
}

}  // namespace
}  // namespace tp::bench
