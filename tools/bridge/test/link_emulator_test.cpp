// Link emulation: loss follows the configured probability, delay and jitter bound the release time,
// the same seed gives the same link.
#include "tools/bridge/link_emulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace tp::bridge {
namespace {

struct Released {
  int id;
  double t;
};

// Submits n datagrams (payload = id) spaced dt apart and releases them on a 0.1 ms clock.
std::vector<Released> Simulate(const EmulationConfig& cfg, int n, double dt) {
  LinkEmulator emu(cfg);
  std::vector<Released> out;
  const double tick = 1e-4;
  int next = 0;
  for (double t = 0; next < n || emu.queued() > 0; t += tick) {
    while (next < n && next * dt <= t + 1e-12) {
      const uint8_t d[4] = {static_cast<uint8_t>(next >> 24), static_cast<uint8_t>(next >> 16),
                            static_cast<uint8_t>(next >> 8), static_cast<uint8_t>(next)};
      emu.Submit(d, 4, next * dt);
      ++next;
    }
    emu.Release(t, [&](const uint8_t* d, int size) {
      EXPECT_EQ(size, 4);
      out.push_back({(d[0] << 24) | (d[1] << 16) | (d[2] << 8) | d[3], t});
    });
  }
  return out;
}

TEST(LinkEmulatorTest, LosesTheConfiguredFraction) {
  EmulationConfig cfg;
  cfg.loss = 0.1;
  cfg.seed = 7;
  LinkEmulator emu(cfg);
  const int n = 100000;
  int kept = 0;
  int released = 0;
  for (int i = 0; i < n; ++i) {
    kept += emu.Submit(reinterpret_cast<const uint8_t*>(&i), 4, 0.0);
    released += emu.Release(0.0, [](const uint8_t*, int) {});
  }
  EXPECT_EQ(emu.lost(), n - kept);
  EXPECT_EQ(released, kept);  // no delay: released at once
  EXPECT_EQ(emu.overflowed(), 0);
  // Binomial(n, 0.1): mean 10000, sigma 94.9; 5 sigma.
  EXPECT_NEAR(static_cast<double>(emu.lost()), 0.1 * n, 5 * std::sqrt(n * 0.1 * 0.9));
}

TEST(LinkEmulatorTest, TheSameSeedGivesTheSameLink) {
  EmulationConfig cfg;
  cfg.loss = 0.3;
  cfg.jitter_ms = 2;
  cfg.delay_ms = 5;
  auto a = Simulate(cfg, 2000, 1e-3);
  auto b = Simulate(cfg, 2000, 1e-3);
  cfg.seed = 2;
  auto c = Simulate(cfg, 2000, 1e-3);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_DOUBLE_EQ(a[i].t, b[i].t);
  }
  bool differs = a.size() != c.size();
  for (size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].id != c[i].id;
  EXPECT_TRUE(differs);
}

TEST(LinkEmulatorTest, DelaysEveryDatagramByTheConfiguredTime) {
  EmulationConfig cfg;
  cfg.delay_ms = 50;
  const auto out = Simulate(cfg, 500, 1e-3);
  ASSERT_EQ(out.size(), 500u);
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].id, static_cast<int>(i));  // no jitter: order kept
    // Released on the first 0.1 ms tick at or after send + 50 ms.
    EXPECT_GE(out[i].t, i * 1e-3 + 0.050 - 1e-9);
    EXPECT_LT(out[i].t, i * 1e-3 + 0.050 + 1e-4 + 1e-9);
  }
}

TEST(LinkEmulatorTest, JitterStaysInItsBoundsAndReorders) {
  EmulationConfig cfg;
  cfg.delay_ms = 20;
  cfg.jitter_ms = 5;
  const int n = 5000;
  const double dt = 1e-3;
  const auto out = Simulate(cfg, n, dt);
  ASSERT_EQ(out.size(), static_cast<size_t>(n));
  double sum = 0;
  int overtaken = 0, highest = -1;
  for (const auto& r : out) {
    const double delay = r.t - r.id * dt;
    EXPECT_GE(delay, 0.015 - 1e-9);
    EXPECT_LE(delay, 0.025 + 1e-4 + 1e-9);
    sum += delay;
    if (r.id < highest) ++overtaken;
    highest = std::max(highest, r.id);
  }
  // Uniform in [15, 25] ms plus half a tick on average; sigma of the mean ~ 0.04 ms.
  EXPECT_NEAR(sum / n, 0.020 + 0.5e-4, 0.0003);
  EXPECT_GT(overtaken, n / 10);  // 10 ms spread over 1 ms spacing reorders many
}

}  // namespace
}  // namespace tp::bridge
