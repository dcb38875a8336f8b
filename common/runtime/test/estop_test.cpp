// EstopGuard against the rules of the e-stop (lcmtypes/estop_t.lcm): stopped at start, engaged
// by anyone or by silence, released only by a new release of a configured station, moving only
// after a new enable. Messages are delivered by hand with their receive times.
#include "common/runtime/estop.hpp"

#include <gtest/gtest.h>

#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp {
namespace {

using testutil::EstopStation;

struct Rig {
  explicit Rig(EstopConfig config = {}, std::function<bool()> fault = {})
      : guard(bus, "test", std::move(config), std::move(fault)) {}
  // `seconds` of 10 ms cycles with the station's state every cycle (when given).
  void Run(double seconds, EstopStation* station) {
    for (int i = 0; i < static_cast<int>(seconds * 100 + 0.5); ++i) {
      now += 0.01;
      if (station) bus.Deliver(channels::kEstop, station->Next(), now);
      guard.Update(now);
    }
  }
  // What a stack's start does: the released station heard, then an enable.
  void StartEnabled(EstopStation* station) {
    Run(0.1, station);
    station->Enable();
    Run(0.1, station);
    ASSERT_TRUE(guard.enabled());
  }
  void Deliver(const estop_t& m) {
    now += 0.01;
    bus.Deliver(channels::kEstop, m, now);
    guard.Update(now);
  }
  testutil::CaptureBus bus;
  EstopGuard guard;
  double now = 100.0;
};

TEST(EstopGuard, StartsStoppedAndAReleaseAloneMovesNothing) {
  Rig rig;
  Lifecycle life;  // a moving process' lifecycle following the guard
  life.Configure(rig.guard.reason());
  rig.Run(1.0, nullptr);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_FALSE(FollowEstop(rig.guard, rig.guard.reason(), &life));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::ESTOPPED);
  EstopStation station("operator", /*released=*/true);
  rig.Run(0.1, &station);
  EXPECT_FALSE(rig.guard.latched()) << "the first released state after the start releases";
  EXPECT_FALSE(rig.guard.enabled()) << "a release does not move anything";
  EXPECT_FALSE(FollowEstop(rig.guard, rig.guard.reason(), &life));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::HOLD);
  rig.Run(2.0, &station);
  EXPECT_FALSE(rig.guard.enabled()) << "the enable count it found at the start is not an enable";
  station.Enable();
  rig.Run(0.02, &station);
  EXPECT_TRUE(rig.guard.enabled());
  EXPECT_EQ(rig.guard.reason(), "");
  EXPECT_TRUE(FollowEstop(rig.guard, rig.guard.reason(), &life));
  EXPECT_EQ(life.state(), NodeState::kInactive) << "enabled: the node's own causes decide";
}

TEST(EstopGuard, SilenceEngagesAndOnlyANewReleaseAndEnableMoveAgain) {
  Rig rig;
  EstopStation station;
  ASSERT_NO_FATAL_FAILURE(rig.StartEnabled(&station));
  rig.Run(0.49, nullptr);
  EXPECT_TRUE(rig.guard.enabled()) << "0.49 s of silence is within the 0.5 s timeout";
  rig.Run(0.03, nullptr);
  EXPECT_TRUE(rig.guard.latched()) << "0.52 s of silence engages";
  EXPECT_NE(rig.guard.reason().find("silent"), std::string::npos) << rig.guard.reason();
  rig.Run(1.0, &station);
  EXPECT_TRUE(rig.guard.latched()) << "the station back with the same counts releases nothing";
  station.Enable();
  rig.Run(0.1, &station);
  EXPECT_TRUE(rig.guard.latched()) << "an enable never releases";
  station.Release();
  rig.Run(0.1, &station);
  EXPECT_FALSE(rig.guard.latched());
  EXPECT_FALSE(rig.guard.enabled());
  station.Enable();
  rig.Run(0.02, &station);
  EXPECT_TRUE(rig.guard.enabled());
}

TEST(EstopGuard, AnyoneEngagesOnlyAConfiguredStationReleases) {
  Rig rig;
  EstopStation station, intruder("intruder", /*released=*/true, /*instance=*/3000);
  ASSERT_NO_FATAL_FAILURE(rig.StartEnabled(&station));
  rig.Deliver(EstopStation::EngageEvent("tp-platform"));
  EXPECT_TRUE(rig.guard.latched()) << "an ENGAGE event from anyone stops at once";
  // A station nobody configured, released with many releases and enables, changes nothing.
  for (int i = 0; i < 5; ++i) {
    intruder.Release();
    intruder.Enable();
    rig.Deliver(intruder.Next());
  }
  rig.Run(0.5, &station);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.guard.counters().ignored_releases, 5);
  // ... but its engaged state engages: engaging is accepted from anyone.
  station.Release();
  rig.Run(0.05, &station);
  station.Enable();
  rig.Run(0.05, &station);
  ASSERT_TRUE(rig.guard.enabled());
  intruder.Engage("pressed");
  rig.Deliver(intruder.Next());
  EXPECT_TRUE(rig.guard.latched());
}

TEST(EstopGuard, ReplayedStatesAndOlderInstancesAreRejectedARestartedStationIsAccepted) {
  Rig rig;
  EstopStation station;
  ASSERT_NO_FATAL_FAILURE(rig.StartEnabled(&station));
  const estop_t released = station.Next();  // captured by an attacker
  rig.Deliver(released);
  station.Engage("pressed");
  rig.Run(0.1, &station);
  ASSERT_TRUE(rig.guard.latched());
  rig.Deliver(released);  // replayed: its seq is behind (the subscriber's order rejects it)
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.guard.rx().reordered, 1);
  estop_t older = released;
  older.instance -= 1;
  older.seq += 1000;
  older.release_count += 5;
  rig.Deliver(older);  // an older instance
  rig.Run(0.1, &station);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.guard.counters().rejected, 1) << "the older instance, rejected by the guard";
  // The station restarts (engaged, counts from zero): its new instance is taken, and released.
  station.Restart(5000);
  rig.Run(0.1, &station);
  EXPECT_TRUE(rig.guard.latched());
  station.Release();
  rig.Run(0.05, &station);
  EXPECT_FALSE(rig.guard.latched());
  station.Enable();
  rig.Run(0.05, &station);
  EXPECT_TRUE(rig.guard.enabled());
}

TEST(EstopGuard, AReleaseWhileAFaultPersistsIsRefusedAndMustBeGivenAgain) {
  bool fault = true;
  Rig rig({}, [&] { return fault; });
  EstopStation station("operator", /*released=*/false);
  rig.Run(0.1, &station);
  station.Release();
  rig.Run(0.1, &station);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.guard.counters().refused_releases, 1);
  fault = false;
  rig.Run(0.5, &station);
  EXPECT_TRUE(rig.guard.latched()) << "a refused release does not come back by itself";
  station.Release();
  rig.Run(0.05, &station);
  EXPECT_FALSE(rig.guard.latched());
}

TEST(EstopGuard, EveryConfiguredStationMustBePresentAndReleased) {
  EstopConfig config;
  config.stations = {"operator", "robot"};
  Rig rig(config);
  EstopStation op("operator"), robot("robot", /*released=*/false, /*instance=*/4000);
  for (int i = 0; i < 20; ++i) {
    rig.Deliver(op.Next());
  }
  EXPECT_TRUE(rig.guard.latched()) << "the robot's station was never heard";
  for (int i = 0; i < 20; ++i) {
    rig.Deliver(op.Next());
    rig.Deliver(robot.Next());
  }
  EXPECT_TRUE(rig.guard.latched()) << "the robot's station is engaged";
  robot.Release();
  for (int i = 0; i < 5; ++i) {
    rig.Deliver(op.Next());
    rig.Deliver(robot.Next());
  }
  EXPECT_FALSE(rig.guard.latched());
}

TEST(EstopGuard, RequireEnableHoldsUntilTheNextEnable) {
  Rig rig;
  EstopStation station;
  ASSERT_NO_FATAL_FAILURE(rig.StartEnabled(&station));
  rig.guard.RequireEnable("wheel fault cleared");
  rig.Run(0.5, &station);
  EXPECT_FALSE(rig.guard.enabled());
  EXPECT_FALSE(rig.guard.latched());
  station.Enable();
  rig.Run(0.02, &station);
  EXPECT_TRUE(rig.guard.enabled());
}

TEST(EstopGuard, TriggerStopsHereAndTellsEveryone) {
  Rig rig;
  rig.bus.Record(channels::kEstop);
  EstopStation station;
  ASSERT_NO_FATAL_FAILURE(rig.StartEnabled(&station));
  rig.guard.Trigger("overrun");
  EXPECT_TRUE(rig.guard.latched());
  estop_t sent{};
  ASSERT_TRUE(rig.bus.Last(channels::kEstop, &sent));
  EXPECT_EQ(sent.kind, +estop_t::ENGAGE);
  EXPECT_TRUE(sent.engaged);
  EXPECT_EQ(sent.source, "test");
}

TEST(EstopGuard, ConfigErrorsNameTheFlag) {
  EstopConfig none;
  none.stations.clear();
  EXPECT_THROW(ValidateEstopConfig(none), std::invalid_argument);
  EstopConfig slow;
  slow.timeout_s = 0;
  try {
    ValidateEstopConfig(slow);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--estop-timeout-s"), std::string::npos);
  }
}

}  // namespace
}  // namespace tp
