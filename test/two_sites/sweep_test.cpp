// The sweep of docs/two_sites.md (label sweep, not in `tools/tp test`; run with `tools/tp sweep`):
// the short scenario on the two-site stacks through the bridges' link emulation at 0, 10, 50, 150,
// 300 and 400 ms each way with 10 % jitter, and 2 % and 10 % loss at 150 ms, each with the
// passivity controllers on and off, the shipped force feedback gain 0.25. Each case prints one
// "[ sweep ]" line of the table (and appends it to $TP_SWEEP_OUT when set) and asserts the
// issue's targets where passivity is on: no sustained oscillation everywhere, the box carried up
// to 300 ms each way.
#include <cstdlib>

#include "test/two_sites/stacks_fixture.hpp"

namespace tp::two_sites {
namespace {

struct Case {
  double delay_ms, loss;
  bool passivity;
};

class SweepTest : public StacksTest, public ::testing::WithParamInterface<Case> {};

bool Carried(const YAML::Node& run) {
  return run.IsMap() && run["box"]["lifted"].as<bool>() && run["box"]["drops"].as<int>() == 0 &&
         run["box"]["final_height_m"].as<double>() > run["box"]["rest_height_m"].as<double>() + 0.03;
}

TEST_P(SweepTest, ShortScenario) {
  const Case c = GetParam();
  constexpr double kGain = 0.25;
  const DelayedRun d = RunDelayed(c.delay_ms, c.loss, kGain, c.passivity);
  ASSERT_TRUE(d.run.IsMap());
  const Passivity& p = d.passivity;
  char line[600];
  std::snprintf(
      line, sizeof line,
      "| %.0f | %.0f %% | %s | %.0f | %s | %.0f / %.0f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | "
      "%.2f / %.2f | %.1f / %.1f felt, %.1f / %.1f remote |",
      c.delay_ms, 100 * c.loss, c.passivity ? "on" : "off", d.rtt_ms, Carried(d.run) ? "yes" : "no",
      1e3 * d.run["remote_hand_error_rms_m"]["left"].as<double>(),
      1e3 * d.run["remote_hand_error_rms_m"]["right"].as<double>(), d.forces[0].sd[2],
      d.forces[1].sd[2], p.dissipated_operator_J[0], p.dissipated_operator_J[1],
      p.dissipated_remote_J[0], p.dissipated_remote_J[1], p.lowest_channel_J[0],
      p.lowest_channel_J[1], p.felt_N[0], p.felt_N[1], p.fed_back_N[0] / kGain,
      p.fed_back_N[1] / kGain);
  std::printf("[ sweep ] %s\n", line);
  if (const char* out = std::getenv("TP_SWEEP_OUT")) {
    if (FILE* f = std::fopen(out, "a")) {
      std::fprintf(f, "%s\n", line);
      std::fclose(f);
    }
  }
  if (!c.passivity) return;  // the comparison: measured, not asserted
  for (const ForceThirds& f : d.forces) EXPECT_LT(f.sd[2], kOscillatingSdN);
  if (c.delay_ms <= 300 && c.loss <= 0.02) ExpectBoxCarried(d.run);
}

std::vector<Case> Cases() {
  std::vector<Case> v;
  for (bool passivity : {true, false}) {
    for (double delay : {0.0, 10.0, 50.0, 150.0, 300.0, 400.0}) v.push_back({delay, 0.0, passivity});
    for (double loss : {0.02, 0.1}) v.push_back({150.0, loss, passivity});
  }
  return v;
}

INSTANTIATE_TEST_SUITE_P(Links, SweepTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::to_string(static_cast<int>(i.param.delay_ms)) + "ms_loss" +
                                  std::to_string(static_cast<int>(100 * i.param.loss)) + "pct_" +
                                  (i.param.passivity ? "passive" : "plain");
                         });

}  // namespace
}  // namespace tp::two_sites
