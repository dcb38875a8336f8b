// The e-stop station against the guard that obeys it (common/runtime/estop.hpp), on an in-memory
// bus, and its control socket from another thread.
#include "tools/estop/station.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "common/runtime/estop.hpp"
#include "tools/estop/control_socket.hpp"

namespace tp::estop {
namespace {

struct Rig {
  explicit Rig(StationOptions o = {}) : station(bus, std::move(o)), guard(bus, "tp-test", {}) {}
  void Run(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 200 + 0.5); ++i) {
      now += 0.005;
      station.Update(now);
      bus.HandleAll();
      guard.Update(MonotonicSeconds());
    }
  }
  MemoryBus bus;
  Station station;
  EstopGuard guard;
  double now = 0;
};

TEST(EstopStation, StartsEngagedAndOnlyItsReleaseAndEnableMoveTheGuard) {
  Rig rig;
  rig.Run(0.3);
  EXPECT_TRUE(rig.station.state().engaged);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.station.Command("enable").rfind("refused", 0), 0u) << "no enable while engaged";
  EXPECT_EQ(rig.station.Command("release").rfind("ok", 0), 0u);
  rig.Run(0.1);
  EXPECT_FALSE(rig.guard.latched());
  EXPECT_FALSE(rig.guard.enabled());
  EXPECT_EQ(rig.station.Command("enable").rfind("ok", 0), 0u);
  rig.Run(0.1);
  EXPECT_TRUE(rig.guard.enabled());
  EXPECT_EQ(rig.station.Command("engage pressed").rfind("ok", 0), 0u);
  rig.Run(0.1);
  EXPECT_TRUE(rig.guard.latched());
  EXPECT_EQ(rig.station.state().reason, "pressed");
  EXPECT_EQ(rig.station.Command("jump").rfind("refused", 0), 0u);
}

TEST(EstopStation, AnEngageFromAnyProcessLatchesTheStationToo) {
  StationOptions o;
  o.released_at_start = true;
  Rig rig(o);
  rig.Run(0.1);
  ASSERT_FALSE(rig.station.state().engaged);
  rig.guard.Trigger("loop overrun");  // a process that faults
  rig.Run(0.1);
  EXPECT_TRUE(rig.station.state().engaged) << "the e-stop state persists in the station";
  EXPECT_NE(rig.station.state().reason.find("loop overrun"), std::string::npos);
  EXPECT_TRUE(rig.guard.latched());
}

TEST(EstopStation, TheStacksStartEnablesOnceEveryAwaitedProcessHolds) {
  StationOptions o;
  o.released_at_start = true;
  o.enable_when_holding = {"tp-test", "tp-other"};
  Rig rig(o);
  HeartbeatPublisher mine(rig.bus, "tp-test", 100), other(rig.bus, "tp-other", 100);
  const std::string none;
  Lifecycle life;  // tp-test's, as a process that moves keeps it
  life.Configure(none);
  auto beat = [&] {
    if (FollowEstop(rig.guard, none, &life)) life.Activate(none);
    mine.Update(rig.now, life.heartbeat_state(), "", LoopStats{}, RxCounters{}, 0, 0);
  };
  for (int i = 0; i < 100; ++i) {
    rig.Run(0.005);
    beat();
  }
  EXPECT_EQ(rig.station.state().enable_count, 0) << "tp-other was never heard";
  for (int i = 0; i < 100; ++i) {
    rig.Run(0.005);
    beat();
    other.Update(rig.now, heartbeat_t::HOLD, "", LoopStats{}, RxCounters{}, 0, 0);
  }
  EXPECT_EQ(rig.station.state().enable_count, 1);
  EXPECT_TRUE(rig.guard.enabled());
}

TEST(EstopControl, CommandsGoThroughTheSocketAndASecondStationIsRefused) {
  const std::string name = ControlSocketName("test-" + std::to_string(getpid()), "udpm://239.255.76.67:7999?ttl=0");
  EXPECT_EQ(name, "tp-estop/test-" + std::to_string(getpid()) + "@239.255.76.67:7999");
  ControlServer server(name);
  EXPECT_THROW(ControlServer again(name), std::runtime_error);
  std::string reply;
  std::thread client([&] { reply = SendControl(name, "status"); });
  int served = 0;
  for (int i = 0; i < 200 && served == 0; ++i)
    served = server.Serve(10, [](const std::string& line) { return "ok got " + line; });
  client.join();
  EXPECT_EQ(served, 1);
  EXPECT_EQ(reply, "ok got status");
  EXPECT_THROW(SendControl(name + "-none", "status"), std::runtime_error);
}

}  // namespace
}  // namespace tp::estop
