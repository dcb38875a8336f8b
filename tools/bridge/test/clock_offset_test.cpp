// ClockOffsetEstimator against a peer clock with a known offset and asymmetric, varying delays.
#include "tools/bridge/clock_offset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tp::bridge {
namespace {

// Peer clock = local + 2.5 s; each ping goes out after fwd us and comes back after back us.
TEST(ClockOffset, TheTruthLiesWithinTheBoundAndTheLeastDelayedSampleWins) {
  constexpr double kOffsetUs = 2.5e6;
  std::mt19937 rng(3);
  std::uniform_real_distribution<> queue(0, 40e3);
  ClockOffsetEstimator e;
  EXPECT_FALSE(e.valid());
  int64_t t1 = 1'800'000'000'000'000;
  double least_rtt = INFINITY;
  for (int k = 0; k < 8; ++k) {
    const double fwd = 150e3 + queue(rng), back = 140e3 + queue(rng);  // asymmetric
    const int64_t t3_peer = t1 + static_cast<int64_t>(fwd + kOffsetUs);
    const int64_t t4 = t1 + static_cast<int64_t>(fwd + back);
    e.AddPong(t3_peer, t4, static_cast<double>(t4 - t1));
    least_rtt = std::min(least_rtt, static_cast<double>(t4 - t1));
    EXPECT_LE(std::abs(e.offset_us() - kOffsetUs), e.uncertainty_us(t4) + 1.0) << k;
    t1 += 100'000;
  }
  EXPECT_NEAR(e.uncertainty_us(t1), 0.5 * least_rtt, 0.5 * least_rtt * 1e-3);
}

TEST(ClockOffset, SameClockSymmetricDelayGivesZeroAndBadSamplesAreIgnored) {
  ClockOffsetEstimator e;
  e.AddPong(1000, 2000, NAN);
  e.AddPong(1000, 2000, -5);
  EXPECT_FALSE(e.valid());
  EXPECT_TRUE(std::isinf(e.uncertainty_us(0)));
  e.AddPong(1'000'500, 1'001'000, 1000);  // sent at 1'000'000, 500 us each way
  EXPECT_TRUE(e.valid());
  EXPECT_DOUBLE_EQ(e.offset_us(), 0.0);
  EXPECT_DOUBLE_EQ(e.uncertainty_us(1'001'000), 500.0);
  // The allowance for drift grows the bound with the sample's age: 100 ppm of 10 s = 1 ms.
  EXPECT_NEAR(e.uncertainty_us(11'001'000), 1500.0, 1e-6);
}

}  // namespace
}  // namespace tp::bridge
