// The real stacks on two hosts (stacks_fixture.hpp), the cases CI runs:
//  - one LAN: LCM multicast with ttl=1 over the veth;
//  - across networks: each site's LCM local (ttl=0), the two tp-bridges with the shipped configs;
//  - the same with 150 ms each way (10 % jitter) added by the bridges' link emulation and the
//    shipped configuration (passivity on, force feedback gain 0.25): the box is carried and the
//    fed-back force does not oscillate;
//  - 50 ms each way with passivity off and twice the shipped gain, which oscillates (so the
//    measure of oscillation can fail).
// The full sweep of delays and losses, with and without passivity: sweep_test.cpp (label sweep).
// Measurements and their spread: docs/two_sites.md. Needs root and network namespaces: skips with
// the reason where they are missing.
#include "test/two_sites/stacks_fixture.hpp"

namespace tp::two_sites {
namespace {

TEST_F(StacksTest, OneLanTtl1TheShortScenarioCarriesTheBox) {
  const YAML::Node run = RunScenario(kSameLanUrl);
  ASSERT_FALSE(HasFailure());
  PrintRun("one LAN (ttl=1)", run);
  PrintForces("one LAN");
  ExpectBoxCarried(run);
}

TEST_F(StacksTest, AcrossNetworksThroughTheBridgesTheShortScenarioCarriesTheBox) {
  ASSERT_NO_FATAL_FAILURE(StartBridges());
  const YAML::Node run = RunScenario(kLocalUrl);
  ASSERT_FALSE(HasFailure());
  PrintRun("bridged, no added delay", run);
  PrintForces("bridged, no added delay");
  PrintPassivity("bridged, no added delay", run);
  ExpectBoxCarried(run);
  const Report r = ParseReport(receiver_);
  EXPECT_EQ(Get(r, "bridge tp-bridge-master", "rx_malformed"), 0);
  std::printf("[ measured ] bridge round trip %.2f ms\n", Get(r, "bridge tp-bridge-master", "rtt_ms"));
}

// 150 ms each way with the shipped configuration: the passivity controllers keep the grip loop
// from oscillating (no per-link gain). An unstable grip loop settles into a limit cycle of 35-45 N
// spread (the case below sees it), so the assertion is that the last third of the carry is
// nowhere near that: under kOscillatingSdN.
TEST_F(StacksTest, AcrossNetworksWith150msEachWayThePassiveLoopCarriesTheBox) {
  const DelayedRun d = RunDelayed(150, 0.0, 0.25, true);
  ASSERT_FALSE(HasFailure());
  ExpectBoxCarried(d.run);
  for (const ForceThirds& f : d.forces) {
    EXPECT_GT(f.held_s, 2.0);
    EXPECT_LT(f.sd[2], kOscillatingSdN) << "the grip loop oscillates across the 150 ms link";
  }
  for (int s = 0; s < 2; ++s) EXPECT_GT(d.passivity.lowest_channel_J[s], -0.5);
}

// Without passivity, twice the shipped gain (0.5) and 100 ms round trip: K g > 2 b / T, the
// handle and the hand oscillate against the box (and the measure above sees it).
TEST_F(StacksTest, AcrossNetworksWith50msEachWayWithoutPassivityTooMuchGainOscillates) {
  const DelayedRun d = RunDelayed(50, 0.0, 0.5, false);
  ASSERT_FALSE(HasFailure());
  double worst = 0;
  for (const ForceThirds& f : d.forces) worst = std::max(worst, f.sd[2]);
  EXPECT_GT(worst, kOscillatingSdN) << "expected a sustained oscillation of the fed-back force";
}

}  // namespace
}  // namespace tp::two_sites
