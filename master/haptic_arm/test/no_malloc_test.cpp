// The control cycle must not allocate. This binary replaces malloc, calloc, realloc,
// posix_memalign, aligned_alloc and memalign (glibc allows the program to interpose them) with
// counting forwarders to glibc's own allocator; operator new and Eigen's aligned allocator both
// end up here. Counting is per thread, so the gtest machinery and other threads do not count.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>

#include "common/runtime/clock.hpp"
#include "master/haptic_arm/ideal_device.hpp"
#include "master/haptic_arm/node.hpp"
#include "common/testing/capture_bus.hpp"
#include "common/testing/estop_station.hpp"
#include "master/haptic_arm/test/rig.hpp"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);
}

namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
inline void Count() {
  if (t_counting) ++t_allocations;
}
}  // namespace

extern "C" {
void* malloc(size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  Count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  Count();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : ENOMEM;
}
}

namespace tp {
namespace {

struct Counting {
  Counting() {
    t_allocations = 0;
    t_counting = true;
  }
  ~Counting() { t_counting = false; }
};

TEST(NoMalloc, TheCounterSeesAllocations) {
  long n;
  {
    Counting c;
    std::vector<double> v(100);
    Eigen::MatrixXd m(10, 10);
    auto p = std::make_unique<int>(3);
    n = t_allocations;
  }
  EXPECT_GE(n, 3);
}

// Runs the controller through every mode and path while counting only inside Update().
TEST(NoMalloc, ControllerCycleDoesNotAllocateInAnyMode) {
  arm_testing::Rig rig;
  rig.StartRunning();
  long allocations = 0;
  int64_t cycles = 0;
  auto run = [&](double seconds) {
    const int n = static_cast<int>(seconds / rig.dt);
    for (int i = 0; i < n; ++i) {
      ControllerInput in;
      rig.Prepare(&in);
      {
        Counting c;
        rig.ctl.Update(in, &rig.out);
        allocations += t_allocations;
      }
      rig.Finish();
      ++cycles;
    }
  };
  rig.f_hand_W = Eigen::Vector3d(5, 3, -2);
  rig.tau_hand_W = Eigen::Vector3d(0.1, -0.05, 0.2);
  run(0.3);                                            // free motion
  rig.feedback.force[0] = 3;
  rig.feedback.valid = true;
  rig.feedback_on = true;
  run(0.1);                                            // remote feedback
  rig.feedback_on = false;
  run(0.1);                                            // feedback goes stale
  rig.platform_v_target = Eigen::Vector3d(0.2, 0, 0.3);
  run(0.3);                                            // moving platform
  rig.platform_on = false;
  run(0.1);                                            // stale platform
  rig.platform_on = true;
  run(0.05);                                           // re-anchoring
  rig.f_hand_W = Eigen::Vector3d(-80, 0, 200);
  rig.tau_hand_W = Eigen::Vector3d(0, 0, 2);
  run(1.0);                                            // walls, clamps, singular neighbourhoods
  rig.sensor_on = false;
  run(0.05);                                           // stale sensor: hold
  rig.sensor_on = true;
  rig.estop = true;
  run(0.05);                                           // e-stop
  rig.estop = false;
  rig.sim.SetFault(1);
  run(0.05);                                           // device fault
  rig.sim.SetFault(0);
  run(0.05);
  const int32_t expected = int32_t{haptic_state_t::FLAG_WORKSPACE_WALL} | haptic_state_t::FLAG_IK_CLAMPED |
                           haptic_state_t::FLAG_PLATFORM_STALE | haptic_state_t::FLAG_SENSOR_STALE |
                           haptic_state_t::FLAG_ESTOP | haptic_state_t::FLAG_DEVICE_FAULT |
                           haptic_state_t::FLAG_FEEDBACK_STALE | haptic_state_t::FLAG_JOINT_LIMIT;
  EXPECT_EQ(rig.seen_flags & expected, expected);  // every path above was taken
  EXPECT_GT(cycles, 2000);
  EXPECT_EQ(allocations, 0);
}

// The node's cycle: device read, subscriber copies, controller, command and state publication,
// heartbeat (with loop statistics). Messages are delivered outside the counted region, as the bus
// thread would.
TEST(NoMalloc, NodeCycleDoesNotAllocate) {
  const HapticArmConfig cfg = LoadHapticArmConfig(ConfigNode::Empty(), "left");
  testutil::CaptureBus bus;
  bus.Record("HAPTIC_LEFT_COMMAND");
  bus.Record("HAPTIC_LEFT_STATE");
  bus.Record("TP_HEARTBEAT");
  HapticArmNode node(bus, cfg, MakeHapticDevice(bus, cfg));
  ArmSim sim(ArmSimConfig{}, cfg.model, 3);
  PeriodicLoop loop(LoopConfig{});
  platform_state_t platform{};
  wrench_t wrench{};
  wrench.valid = true;
  long allocations = 0;
  double t = 100.0;  // simulated monotonic time
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  for (int k = 0; k < 1500; ++k) {
    t += 0.001;
    haptic_sensor_t s{};
    sim.FillSensor(&s);
    s.seq = k;
    bus.Deliver("HAPTIC_LEFT_SENSOR", s, t);
    platform.seq = k;
    bus.Deliver("PLATFORM_STATE", platform, t);
    wrench.seq = k;
    bus.Deliver("REMOTE_LEFT_WRENCH", wrench, t);
    bus.Deliver(channels::kEstop, station.Next(), t);  // released and enabled, as by a stack's start
    if (k < 300) {
      node.Cycle(t, 0.001, &loop);  // warm-up: tare, first publications size the buffers
    } else {
      Counting c;
      node.Cycle(t, 0.001, &loop);
      allocations += t_allocations;
    }
    haptic_command_t cmd{};
    ASSERT_TRUE(bus.Last("HAPTIC_LEFT_COMMAND", &cmd));
    sim.ApplyCommand(cmd);
    sim.Step(0.001, Eigen::Vector3d(0, 4, 0), Eigen::Vector3d::Zero());
  }
  EXPECT_EQ(node.controller().mode(), ArmMode::kRunning);
  EXPECT_EQ(bus.count("HAPTIC_LEFT_STATE"), 1500);
  EXPECT_GE(bus.count("TP_HEARTBEAT"), 10);
  EXPECT_EQ(allocations, 0);
}

// The same cycle with the in-process device (its Read and Write are in the counted region too).
TEST(NoMalloc, NodeCycleWithTheIdealDeviceDoesNotAllocate) {
  HapticArmConfig cfg = LoadHapticArmConfig(ConfigNode::Empty(), "left");
  cfg.device_backend = "ideal";
  testutil::CaptureBus bus;
  bus.Record("HAPTIC_LEFT_STATE");
  bus.Record("TP_HEARTBEAT");
  auto device = std::make_unique<IdealHapticDevice>(cfg);
  IdealHapticDevice& arm = *device;
  HapticArmNode node(bus, cfg, std::move(device));
  PeriodicLoop loop(LoopConfig{});
  long allocations = 0;
  double t = 100.0;
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  for (int k = 0; k < 1500; ++k) {
    t += 0.001;
    bus.Deliver(channels::kEstop, station.Next(), t);
    arm.SetOperatorWrench(Eigen::Vector3d(0, k < 300 ? 0 : 4, 0), Eigen::Vector3d::Zero());
    if (k < 300) {
      node.Cycle(t, 0.001, &loop);
    } else {
      Counting c;
      node.Cycle(t, 0.001, &loop);
      allocations += t_allocations;
    }
  }
  EXPECT_EQ(node.controller().mode(), ArmMode::kRunning);
  EXPECT_GT(arm.commands_taken(), 1400);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace tp
