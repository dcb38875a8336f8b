#include "bench/loop/jitter.hpp"

#include <gtest/gtest.h>

namespace tp::bench {
namespace {

constexpr double kT = 0.001;
constexpr double kT0 = 12345.678;  // a monotonic clock a few hours after boot

// Cycles whose bodies take body_s.
std::vector<CycleTimes> Cycles(const std::vector<double>& wake_s, double body_s = 5e-6) {
  std::vector<CycleTimes> c;
  for (double w : wake_s) c.push_back({w, w + body_s});
  return c;
}

TEST(AnalyzeCycles, SeesAConstantLatencyAsZeroJitter) {
  std::vector<double> w{kT0};
  for (int k = 1; k < 1000; ++k) w.push_back(kT0 + k * kT + 20e-6);
  const WakeAnalysis a = AnalyzeCycles(Cycles(w), kT);
  EXPECT_EQ(a.cycles, 1000);
  EXPECT_EQ(a.missed_slots, 0);
  EXPECT_NEAR(a.period_s.p50, kT, 1e-9);
  EXPECT_NEAR(a.jitter_s.p50, 0.0, 1e-9);
  EXPECT_NEAR(a.jitter_s.max, 20e-6, 1e-9);        // only the first period is longer
  EXPECT_NEAR(a.wake_latency_s.p50, 20e-6, 1e-9);
  EXPECT_NEAR(a.wake_latency_s.min, 0.0, 1e-12);   // the first wake-up is its own deadline
}

TEST(AnalyzeCycles, SeesAlternatingLateWakeUpsAsJitterOfTheirLateness) {
  std::vector<double> w;
  for (int k = 0; k < 1000; ++k) w.push_back(kT0 + k * kT + (k % 2 == 1 ? 50e-6 : 0.0));
  const WakeAnalysis a = AnalyzeCycles(Cycles(w), kT);
  EXPECT_NEAR(a.jitter_s.p50, 50e-6, 1e-9);
  EXPECT_NEAR(a.jitter_s.max, 50e-6, 1e-9);
  EXPECT_NEAR(a.period_s.min, kT - 50e-6, 1e-9);
  EXPECT_NEAR(a.period_s.max, kT + 50e-6, 1e-9);
  EXPECT_NEAR(a.wake_latency_s.p50, 0.0, 1e-9);    // 500 of 1000 are on time
  EXPECT_NEAR(a.wake_latency_s.p99, 50e-6, 1e-9);
}

TEST(AnalyzeCycles, SkipsTheSlotsABodyOverranLikePeriodicLoop) {
  // Cycle 1's body runs until 3.5 periods: deadlines 2 and 3 are skipped, cycle 2 is due at 4.
  std::vector<CycleTimes> c{{kT0, kT0 + 1e-6}, {kT0 + kT, kT0 + 3.5 * kT},
                            {kT0 + 4 * kT + 10e-6, kT0 + 4 * kT + 11e-6}};
  const WakeAnalysis a = AnalyzeCycles(c, kT);
  EXPECT_EQ(a.missed_slots, 2);
  EXPECT_NEAR(a.wake_latency_s.max, 10e-6, 1e-9);
  EXPECT_NEAR(a.period_s.max, 3 * kT + 10e-6, 1e-9);
}

TEST(AnalyzeCycles, MeasuresAWakeUpLaterThanOnePeriodInFull) {
  // Preempted while asleep: cycle 1 wakes 1.5 periods after its deadline.
  const WakeAnalysis a = AnalyzeCycles(Cycles({kT0, kT0 + 2.5 * kT, kT0 + 3 * kT}), kT);
  EXPECT_NEAR(a.wake_latency_s.max, 1.5 * kT, 1e-9);
  EXPECT_EQ(a.missed_slots, 1);  // slot 2 passed while cycle 1 ran
  EXPECT_NEAR(a.wake_latency_s.p50, 0.0, 1e-9);
}

TEST(AnalyzeCycles, KeepsWarmUpCyclesOutOfTheStatisticsButUsesThemForDeadlines) {
  std::vector<double> w;
  for (int k = 0; k < 10; ++k) w.push_back(kT0 + k * kT + (k < 5 ? 300e-6 * (k > 0) : 7e-6));
  const WakeAnalysis a = AnalyzeCycles(Cycles(w), kT, 5);
  EXPECT_EQ(a.cycles, 5);
  EXPECT_NEAR(a.wake_latency_s.min, 7e-6, 1e-9);
  EXPECT_NEAR(a.wake_latency_s.max, 7e-6, 1e-9);
  EXPECT_EQ(a.period_s.count, 5);                 // the first measured one spans the boundary
  EXPECT_NEAR(a.period_s.min, kT - 293e-6, 1e-9);  // w[5] - w[4]: 300 us late to 7 us late
  EXPECT_NEAR(a.period_s.max, kT, 1e-9);
}

TEST(AnalyzeCycles, CountsWakeUpsRoundedANanosecondEarlyAsOnTime) {
  std::vector<double> w{kT0};
  for (int k = 1; k < 100; ++k) w.push_back(kT0 + k * kT - 0.5e-9);
  const WakeAnalysis a = AnalyzeCycles(Cycles(w), kT);
  EXPECT_EQ(a.missed_slots, 0);
  EXPECT_EQ(a.wake_latency_s.max, 0.0);
}

TEST(AnalyzeCycles, IsEmptyWithoutCycles) {
  EXPECT_EQ(AnalyzeCycles({}, kT).cycles, 0);
  EXPECT_EQ(AnalyzeCycles(Cycles({kT0}), kT).period_s.count, 0);
}

ReceivedHeartbeat Beat(const std::string& process, int64_t seq, int64_t cycles, int64_t overruns,
                       double jitter_p99_s, int8_t state = heartbeat_t::RUNNING) {
  ReceivedHeartbeat b;
  b.msg.process = process;
  b.msg.seq = seq;
  b.msg.utime = 1700000000000000 + seq * 100000;  // 10 Hz
  b.msg.state = state;
  b.msg.cycles = cycles;
  b.msg.overruns = overruns;
  b.msg.period_target_s = kT;
  b.msg.period_p50_s = kT;
  b.msg.period_max_s = kT + jitter_p99_s * 2;
  b.msg.jitter_p99_s = jitter_p99_s;
  return b;
}

TEST(AnalyzeHeartbeats, GroupsMatchingProcessesAndTakesDeltasOverTheRun) {
  std::vector<ReceivedHeartbeat> beats;
  for (int i = 0; i <= 10; ++i) {
    if (i == 4 || i == 5) continue;  // two heartbeats lost
    beats.push_back(Beat("tp-haptic-arm-left", i, 1000 + 100 * i, i / 3, 10e-6 * (i + 1),
                         i == 0 ? heartbeat_t::STARTING : heartbeat_t::RUNNING));
    beats.push_back(Beat("tp-haptic-arm-right", i, 500 + 100 * i, 0, 5e-6));
    beats.push_back(Beat("tp-platform", i, 50 * i, 0, 1e-3));
  }
  const auto out = AnalyzeHeartbeats(beats, std::regex("haptic-arm"));
  ASSERT_EQ(out.size(), 2u);
  const HeartbeatAnalysis& left = out[0];
  EXPECT_EQ(left.process, "tp-haptic-arm-left");
  EXPECT_EQ(left.heartbeats, 9);
  EXPECT_EQ(left.heartbeats_lost, 2);
  EXPECT_EQ(left.not_running, 1);
  EXPECT_NEAR(left.elapsed_s, 1.0, 1e-9);
  EXPECT_EQ(left.cycles, 1000);
  EXPECT_NEAR(left.rate_hz, 1000.0, 1e-9);
  EXPECT_EQ(left.overruns, 3);
  EXPECT_NEAR(left.jitter_p99_s.max, 110e-6, 1e-12);
  EXPECT_NEAR(left.period_max_s.max, kT + 220e-6, 1e-12);
  EXPECT_EQ(out[1].process, "tp-haptic-arm-right");
  EXPECT_NEAR(out[1].jitter_p99_s.p50, 5e-6, 1e-12);
}

TEST(AnalyzeHeartbeats, IsEmptyWhenNothingMatches) {
  EXPECT_TRUE(AnalyzeHeartbeats({Beat("tp-platform", 0, 0, 0, 0)}, std::regex("arm")).empty());
}

}  // namespace
}  // namespace tp::bench
