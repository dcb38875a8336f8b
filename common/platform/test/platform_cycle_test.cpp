#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// The acceleration limiter steps from the last demand, not from what the wheels realised: with
// the wheels held at 0 (they do not follow a command 74 deg away, so the alignment gate lets the
// platform creep at most) the demand still grows at accel_max along the controller's direction,
// up to speed_max; stepping from the realised velocity it would stay within accel_max dt of the
// creep. Released, the wheels turn and the steering takes the demand up at accel_max.
TEST(PlatformCycle, TheDemandGrowsWhileTheWheelsTurnAndIsTakenUpAtTheControllersAcceleration) {
  const WheelGeometry g;
  const PlatformCycleConfig c;
  PlatformCycle cycle(g, c);
  CycleInput in = Nominal();
  in.p_PL = Vector2d(0.9, 0.8);  // the optimum 0.28 m ahead and 1.0 m to the left
  in.p_PR = Vector2d(0.9, 1.2);
  CycleOutput out;
  for (int k = 0; k < 250; ++k) {  // 1 s, wheels held
    out = cycle.Update(in);
    EXPECT_LE(out.v_des.norm(), c.controller.accel_max * in.dt * (k + 1) + 1e-12);
  }
  EXPECT_NEAR(out.v_des.head<2>().norm(), c.controller.speed_max, 1e-9);
  EXPECT_NEAR(std::atan2(out.v_des.y(), out.v_des.x()), std::atan2(out.target.y, out.target.x), 1e-6);
  EXPECT_LT(out.wheels.v_cmd.norm(), 0.25 * c.controller.speed_max);  // the creep
  const double kappa = cycle.kappa();
  auto on_sphere = [&](const Vector3d& v) { return std::hypot(v.x(), v.y(), v.z() / kappa); };
  double prev = on_sphere(out.wheels.v_cmd);
  for (int k = 0; k < 500; ++k) {  // 2 s, the wheels following at their top rate
    for (int i = 0; i < kPlatformWheels; ++i) {
      in.measured_angle[i] += std::clamp(out.wheels.angle[i] - in.measured_angle[i],
                                         -g.steer_rate_max * in.dt, g.steer_rate_max * in.dt);
    }
    out = cycle.Update(in);
    EXPECT_LE(on_sphere(out.wheels.v_cmd), prev + c.controller.accel_max * in.dt + 1e-9);
    prev = on_sphere(out.wheels.v_cmd);
  }
  EXPECT_NEAR(out.wheels.v_cmd.head<2>().norm(), out.v_des.head<2>().norm(), 1e-3);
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

// The platform as an ideal kinematic body (it does what the wheels are told, the steering follows
// at once) under handles that move over ground as one rigid body: translating at v_W and turning
// at w about the operator at o_W (W = the platform's start frame). Returns the last output.
struct Follow {
  Vector2d v_W = Vector2d::Zero();
  double w = 0;
  Vector2d o_W{1.0, 0.0};
};
CycleOutput FollowFor(PlatformCycle* cycle, const Follow& f, double seconds) {
  CycleInput in = Nominal();
  in.handle_velocity_valid = true;
  Vector2d p_WL(0.62, -0.2), p_WR(0.62, 0.2), o = f.o_W;  // at the optimum (0.2 + 0.42)
  Vector3d X_WP = Vector3d::Zero();
  CycleOutput out;
  auto velocity = [&](const Vector2d& p) { return Vector2d(f.v_W + f.w * Vector2d(o.y() - p.y(), p.x() - o.x())); };
  for (int k = 0; k < std::lround(seconds / in.dt); ++k) {
    const double c = std::cos(X_WP.z()), s = std::sin(X_WP.z());
    auto to_P = [&](const Vector2d& v) { return Vector2d(c * v.x() + s * v.y(), -s * v.x() + c * v.y()); };
    in.p_PL = to_P(p_WL - X_WP.head<2>());
    in.p_PR = to_P(p_WR - X_WP.head<2>());
    in.v_PL = to_P(velocity(p_WL));
    in.v_PR = to_P(velocity(p_WR));
    out = cycle->Update(in);
    in.measured_angle = out.wheels.angle;
    const Vector3d& v = out.wheels.v_cmd;
    X_WP += in.dt * Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
    const Vector2d vl = velocity(p_WL), vr = velocity(p_WR), vo = velocity(o);
    p_WL += in.dt * vl;
    p_WR += in.dt * vr;
    o += in.dt * vo;
  }
  return out;
}

// A P-controller lags a target moving at v by v / K (plus its dead band); fed forward, the
// target's own velocity leaves only what the dead band allows.
TEST(PlatformCycle, FeedForwardRemovesTheLagBehindAWalkingOperator) {
  const WheelGeometry g;
  PlatformCycleConfig paper;
  paper.controller.feedforward = 0;
  PlatformCycleConfig ff;
  ASSERT_EQ(ff.controller.feedforward, 1.0);
  const Follow walk{.v_W = Vector2d(-0.4, 0.0)};  // the operator walks towards the platform
  PlatformCycle p_only(g, paper), with_ff(g, ff);
  const CycleOutput a = FollowFor(&p_only, walk, 5.0), b = FollowFor(&with_ff, walk, 5.0);
  const double lag = 0.4 / paper.controller.gain_translation + paper.controller.deadband_translation;
  EXPECT_NEAR(a.target.x, -lag, 1e-3);
  EXPECT_NEAR(a.target.y, 0.0, 1e-9);
  EXPECT_LE(std::hypot(b.target.x, b.target.y), ff.controller.deadband_translation + 1e-3);
  EXPECT_NEAR(b.feedforward.x(), -0.4, 1e-6);
  EXPECT_NEAR(b.wheels.v_cmd.x(), -0.4, 1e-3);
}

// The same for turning: the operator turns on the spot at 0.5 rad/s (yaw lag w / K_r without).
TEST(PlatformCycle, FeedForwardRemovesTheLagBehindATurningOperator) {
  const WheelGeometry g;
  PlatformCycleConfig paper;
  paper.controller.feedforward = 0;
  const PlatformCycleConfig ff;
  const Follow turn{.w = 0.5};
  PlatformCycle p_only(g, paper), with_ff(g, ff);
  const CycleOutput a = FollowFor(&p_only, turn, 8.0), b = FollowFor(&with_ff, turn, 8.0);
  EXPECT_NEAR(a.target.psi, 0.5 / paper.controller.gain_rotation + paper.controller.deadband_rotation, 2e-3);
  EXPECT_LE(std::abs(b.target.psi), ff.controller.deadband_rotation + 1e-3);
  EXPECT_LE(std::hypot(b.target.x, b.target.y), ff.controller.deadband_translation + 1e-3);
  EXPECT_NEAR(b.wheels.v_cmd.z(), 0.5, 1e-3);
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
