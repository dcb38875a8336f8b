#include <gtest/gtest.h>

#include <random>

#include "common/platform/platform_cycle.hpp"
#include "tp/platform_target_t.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

CycleInput Nominal() {
  CycleInput in;
  in.handles_valid = true;
  in.mounting = SymmetricMounting(0.4, 0.2);
  in.r_opt = 0.42;
  in.p_PL = Vector2d(0.9, -0.2);
  in.p_PR = Vector2d(0.9, 0.2);
  return in;
}

TEST(PlatformCycle, DrivesTowardsTheOptimumAndRestsInTheDeadBand) {
  const WheelGeometry g;
  PlatformCycle cycle(g, PlatformCycleConfig{});
  CycleInput in = Nominal();
  CycleOutput out;
  for (int k = 0; k < 500; ++k) {
    out = cycle.Update(in);
    in.measured_angle = out.wheels.angle;
  }
  // Optimum: 0.9 - sqrt(0.42^2) - 0.2 = 0.28 m ahead: the platform drives forward.
  EXPECT_NEAR(out.target.x, 0.28, 1e-12);
  EXPECT_GT(out.wheels.v_cmd.x(), 0.3);
  EXPECT_NEAR(out.wheels.v_cmd.y(), 0.0, 1e-12);
  in.p_PL.x() = in.p_PR.x() = 0.62 + 0.005;  // inside the 1 cm dead band
  for (int k = 0; k < 500; ++k) out = cycle.Update(in);
  EXPECT_TRUE(out.target_flags & platform_target_t::FLAG_DEADBAND);
  EXPECT_EQ(out.wheels.v_cmd, Vector3d::Zero());
}

TEST(PlatformCycle, StopsWithTheConfiguredDecelerationAndRespectsAllBoundsOnTheWay) {
  const WheelGeometry g;
  PlatformCycleConfig c;
  PlatformCycle cycle(g, c);
  CycleInput in = Nominal();
  in.p_PL = Vector2d(3.0, -0.2);  // far away: full speed
  in.p_PR = Vector2d(3.0, 0.2);
  for (int k = 0; k < 1000; ++k) {
    const CycleOutput out = cycle.Update(in);
    in.measured_angle = out.wheels.angle;
    EXPECT_LE(out.wheels.v_cmd.head<2>().norm(), c.controller.speed_max + 1e-12);
  }
  EXPECT_NEAR(cycle.v_cmd().head<2>().norm(), c.controller.speed_max, 1e-9);
  in.stop = true;
  Vector3d prev = cycle.v_cmd();
  int steps = 0;
  while (cycle.v_cmd().norm() > 0 && steps < 1000) {
    const CycleOutput out = cycle.Update(in);
    in.measured_angle = out.wheels.angle;
    EXPECT_LE((out.wheels.v_cmd - prev).head<2>().norm(), c.controller.stop_decel * in.dt + 1e-12);
    prev = out.wheels.v_cmd;
    ++steps;
  }
  // 0.8 m/s at 1.5 m/s^2: 0.533 s = 134 cycles of 4 ms.
  EXPECT_EQ(steps, 134);
}

TEST(PlatformCycle, FallsBackToManipulabilityWithoutTheOperator) {
  const WheelGeometry g;
  PlatformCycleConfig c;
  c.strategy = Strategy::kArmWorkspace;
  PlatformCycle ws(g, c), plain(g, PlatformCycleConfig{});
  CycleInput in = Nominal();
  in.p_PL.x() = in.p_PR.x() = 0.7;
  in.operator_valid = false;
  CycleOutput a = ws.Update(in), b = plain.Update(in);
  EXPECT_TRUE(a.target_flags & platform_target_t::FLAG_NO_OPERATOR);
  EXPECT_EQ(a.strategy_used, Strategy::kManipulability);
  EXPECT_EQ(a.target.x, b.target.x);
  // With the operator's shoulders 0.1 m behind the handles (bent arms) the effective handles
  // move towards the platform and the target moves back.
  in.operator_valid = true;
  in.p_PSl = Vector2d(0.8, -0.2);
  in.p_PSr = Vector2d(0.8, 0.2);
  a = ws.Update(in);
  EXPECT_EQ(a.strategy_used, Strategy::kArmWorkspace);
  EXPECT_NEAR(a.p_PL_eff.x(), 0.55, 1e-12);
  EXPECT_NEAR(a.target.x, b.target.x - 0.15, 1e-12);
}

TEST(PlatformCycle, WithoutHandlesCommandsNothing) {
  const WheelGeometry g;
  PlatformCycle cycle(g, PlatformCycleConfig{});
  CycleInput in = Nominal();
  in.handles_valid = false;
  const CycleOutput out = cycle.Update(in);
  EXPECT_FALSE(out.target_valid);
  EXPECT_EQ(out.wheels.v_cmd, Vector3d::Zero());
}

}  // namespace
}  // namespace tp
