// The paper's circle (config/scenarios/paper_path.yaml: a full circle walked sideways, facing its
// centre E) driven through the platform's control chain: the simulated operator of tp-master-sim
// (WalkPlan, Walker) walks the path at full speed, never waiting; his hands hold the handles
// where his torso carries them; PlatformCycle (optimisation, P-controller with feed-forward,
// limiters, SteeringCoordinator) drives the simulated wheel modules of tp-master-sim
// (PlatformSim, over the wheel CAN protocol) with the shipped config/platform.yaml. In the circle
// the instantaneous centre of rotation swings round the rear wheels with every weave of the walk
// (each wheel's direction winds on by a full turn about every 1.8 m), so wheels must turn round.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/can/wheel_protocol.hpp"
#include "common/config/config.hpp"
#include "common/geometry/geometry.hpp"
#include "common/platform/optimisation.hpp"
#include "common/platform/platform_cycle.hpp"
#include "common/scenario/scenario.hpp"
#include "master/master_sim/walk.hpp"
#include "master/platform/platform_config.hpp"
#include "master/wheel_sim/platform_sim.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::string RootFile(const std::string& relative) {
  return std::string(std::getenv("TP_ROOT")) + "/" + relative;
}

// What the walk through the circle asked of the platform and how it went.
struct CircleWalk {
  double circle_s = 0;         // time the operator spent in the circle [s]
  double longest_stop_s = 0;   // longest stretch with the platform commanded to rest while he walks
  int long_stops = 0;          // stops longer than 0.2 s
  int rest_turn_rounds = 0;    // a wheel turned by more than 90 deg while the platform stood
  double max_steer_angle = 0;  // largest commanded or measured |phi| [rad]
  double max_handle_error = 0; // largest distance of a handle from its optimal place [m]
};

CircleWalk WalkTheCircle(const std::string& style, double flip_share) {
  const Scenario scenario = LoadScenarioFile(RootFile("config/scenarios/paper_path.yaml"));
  const WalkPlan plan(scenario, WalkStylePreset(style), 1);
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadFile(RootFile("config/platform.yaml")));
  cfg.cycle.steering.flip_share = flip_share;
  PlatformCycle cycle(cfg.geometry, cfg.cycle);
  const ArmMounting mounting = SymmetricMounting(cfg.fallback_d_P, cfg.fallback_n_P);
  constexpr double kROpt = 0.42;  // the arms' radius of best manipulability (FakeArms, haptic_arm.yaml)
  // Where the operator's hands and shoulders are in his torso frame (config/master_sim.yaml).
  const Vector2d p_OLh(0.37, 0.25), p_ORh(0.37, -0.25), p_OSl(0.0, 0.19), p_OSr(0.0, -0.19);

  Walker walker(plan);
  // The platform starts where it is optimal for the operator at S: the handles at r_opt in front
  // of the arm bases, facing him (x_P towards him).
  const double yaw0 = walker.yaw();
  const Vector2d hands0 = walker.p() + Eigen::Rotation2Dd(yaw0) * Vector2d(0.37, 0.0);
  const Vector2d p_P0 = hands0 + Eigen::Rotation2Dd(yaw0) * Vector2d(cfg.fallback_n_P + kROpt, 0.0);
  PlatformSimConfig sim_cfg;
  sim_cfg.geometry = cfg.geometry;
  sim_cfg.initial_x = p_P0.x();
  sim_cfg.initial_y = p_P0.y();
  sim_cfg.initial_psi = WrapAngle(yaw0 + M_PI);
  PlatformSim sim(sim_cfg);
  WheelArray measured{};
  cycle.Reset(measured);

  CircleWalk r;
  const double dt = 1.0 / cfg.rate_hz;
  double stop_s = 0;
  WheelArray angle_at_stop{}, angle_prev{};
  uint8_t counter = 0;
  std::vector<CanFrame> status;
  for (double t = 0; !walker.done() && t < 300; t += dt) {
    walker.Step(dt, 1.0);
    const bool in_circle = plan.At(walker.s()).face;
    const Eigen::Rotation2Dd R_WO(walker.yaw()), R_PW(-sim.psi());
    const Vector2d p_WP(sim.x(), sim.y());
    auto in_P = [&](const Vector2d& p_O) { return Vector2d(R_PW * (walker.p() + R_WO * p_O - p_WP)); };
    auto velocity_in_P = [&](const Vector2d& p_O) {  // carried by the torso, over ground, in P
      const Vector2d r_W = R_WO * p_O;
      return Vector2d(R_PW * (walker.v() + walker.yaw_rate() * Vector2d(-r_W.y(), r_W.x())));
    };
    CycleInput in;
    in.handles_valid = true;
    in.p_PL = in_P(p_OLh);
    in.p_PR = in_P(p_ORh);
    in.handle_velocity_valid = true;
    in.v_PL = velocity_in_P(p_OLh);
    in.v_PR = velocity_in_P(p_ORh);
    in.mounting = mounting;
    in.r_opt = kROpt;
    in.operator_valid = true;
    in.p_PSl = in_P(p_OSl);
    in.p_PSr = in_P(p_OSr);
    in.forward = WrapAngle(walker.yaw() - sim.psi());
    in.measured_angle = measured;
    in.dt = dt;
    const CycleOutput out = cycle.Update(in);

    for (int i = 0; i < kPlatformWheels; ++i) {
      wheelcan::Setpoint s;
      s.angle = out.wheels.angle[i];
      s.speed = out.wheels.speed[i];
      s.enable = true;
      s.counter = counter;
      sim.OnFrame(wheelcan::EncodeSetpoint(i, s));
    }
    sim.OnFrame(wheelcan::EncodeSync(counter++));
    status.clear();
    sim.Step(dt, &status);
    for (int i = 0; i < kPlatformWheels; ++i) {
      angle_prev[i] = measured[i];
      measured[i] = sim.wheel_angle(i);
      r.max_steer_angle = std::max({r.max_steer_angle, std::abs(measured[i]), std::abs(out.wheels.angle[i])});
    }
    if (!in_circle) continue;
    r.circle_s += dt;
    r.max_handle_error = std::max(r.max_handle_error, std::hypot(out.target.x, out.target.y));
    // A stop: the commanded motion of the fastest wheel below 1 cm/s while the operator walks.
    double wheel_speed = 0;
    for (double v : out.wheels.speed) wheel_speed = std::max(wheel_speed, std::abs(v));
    const bool stopped = wheel_speed < 0.01 && walker.speed() > 0.05;
    if (stopped && stop_s == 0) angle_at_stop = angle_prev;
    if (stopped && stop_s < 0.2 && stop_s + dt >= 0.2) ++r.long_stops;
    stop_s = stopped ? stop_s + dt : 0.0;
    r.longest_stop_s = std::max(r.longest_stop_s, stop_s);
    if (stopped) {
      for (int i = 0; i < kPlatformWheels; ++i) {
        if (std::abs(measured[i] - angle_at_stop[i]) > M_PI / 2) {
          ++r.rest_turn_rounds;
          angle_at_stop[i] = measured[i];
        }
      }
    }
  }
  return r;
}

double ShippedFlipShare() {
  return LoadPlatformNodeConfig(ConfigNode::LoadFile(RootFile("config/platform.yaml"))).cycle.steering.flip_share;
}

TEST(SteeringCircle, TheExperiencedOperatorsCircleNeedsNoStopAtRest) {
  ASSERT_GT(ShippedFlipShare(), 0) << "config/platform.yaml: steering.flip_share";
  const double range = LoadPlatformNodeConfig(ConfigNode::Empty()).geometry.steer_angle_max;
  const CircleWalk w = WalkTheCircle("experienced", ShippedFlipShare());
  EXPECT_GT(w.circle_s, 10.0);  // the circle was walked
  EXPECT_EQ(w.rest_turn_rounds, 0);
  EXPECT_LE(w.longest_stop_s, 0.2);
  EXPECT_LE(w.max_steer_angle, range + 1e-6);  // never past the steering range
  EXPECT_LT(w.max_handle_error, 0.2);          // the platform kept up
  RecordProperty("longest_stop_s", std::to_string(w.longest_stop_s));
}

// ... and the test can fail: without turning light wheels round on the way (flip_share 0, the
// steering before issue 20) the same circle stops the platform to turn wheels round at rest, as
// the demo did.
TEST(SteeringCircle, WithoutTurningRoundOnTheWayTheCircleStopsThePlatform) {
  const CircleWalk w = WalkTheCircle("experienced", 0.0);
  EXPECT_GT(w.longest_stop_s, 0.2);
  EXPECT_GT(w.rest_turn_rounds, 0);
}

// The unexperienced operator's circle (radius 1.2 m, weaving by 0.22 m) still stops the platform
// (a heavy wheel, the instantaneous centre far from it, reaching the end of its range: 5 stops of
// up to 0.9 s in 32 s of circle, against 7 of up to 1.6 s without turning round on the way): not
// solved yet (issue 20). What holds: fewer turn-rounds at rest and shorter stops, the range kept,
// the platform no further behind.
TEST(SteeringCircle, TheUnexperiencedOperatorsCircleStopsLessThanWithoutTurningRoundOnTheWay) {
  const double range = LoadPlatformNodeConfig(ConfigNode::Empty()).geometry.steer_angle_max;
  const CircleWalk on = WalkTheCircle("unexperienced", ShippedFlipShare());
  const CircleWalk off = WalkTheCircle("unexperienced", 0.0);
  EXPECT_LT(on.rest_turn_rounds, off.rest_turn_rounds);
  EXPECT_LT(on.long_stops, off.long_stops);
  EXPECT_LT(on.longest_stop_s, off.longest_stop_s);
  EXPECT_LE(on.max_steer_angle, range + 1e-6);
  EXPECT_LE(on.max_handle_error, off.max_handle_error + 0.02);
}

}  // namespace
}  // namespace tp
