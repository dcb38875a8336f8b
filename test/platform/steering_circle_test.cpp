// The paper's circle (config/scenarios/paper_path.yaml: a full circle walked sideways, facing its
// centre E) driven through the platform's control chain: the simulated operator of tp-master-sim
// (WalkPlan, Walker) walks the path at full speed, never waiting; his hands hold the handles
// where his torso carries them; PlatformCycle (optimisation, P-controller with feed-forward,
// limiters, SteeringCoordinator) drives the simulated wheel modules of tp-master-sim
// (PlatformSim, over the wheel CAN protocol) with the shipped config/platform.yaml. In the circle
// the instantaneous centre of rotation swings round the rear wheels with every weave of the walk
// (each wheel's direction winds on by a full turn about every 1.8 m), so wheels must turn round.
// The whole path is walked too (Part::kWholePath); TP_STEER_TRACE=1 prints every stop longer than
// 0.2 s, TP_STEER_CSV=DIR writes every cycle to DIR/steer_<style>.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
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

// One stop of the platform while the operator walks.
struct Stop {
  double t = 0, s = 0, duration_s = 0;
  bool in_circle = false;
  WheelArray measured{}, commanded{}, share{};  // at its start; share: of the fastest wheel before
};

// What the walk asked of the platform and how it went (in the circle, or over the whole path).
struct CircleWalk {
  double circle_s = 0;         // time the operator spent in the part measured [s]
  double longest_stop_s = 0;   // longest stretch with the platform commanded to rest while he walks
  int long_stops = 0;          // stops longer than 0.2 s
  int rest_turn_rounds = 0;    // a wheel turned by more than 90 deg while the platform stood
  double max_steer_angle = 0;  // largest commanded or measured |phi| [rad]
  double max_handle_error = 0; // largest distance of a handle from its optimal place [m]
  double max_decel = 0;        // largest drop of the commanded speed |(xdot, ydot)| per second [m/s^2]
  std::vector<Stop> stops;     // those longer than 0.2 s
};

enum class Part { kCircle, kWholePath };

// Each wheel's share of the fastest wheel's speed for platform velocity v (in P).
WheelArray Shares(const WheelGeometry& g, const Vector3d& v) {
  WheelArray share{};
  double f_max = 0;
  for (int i = 0; i < kPlatformWheels; ++i) {
    share[i] = WheelVelocity(v, g.p_PW[i]).norm();
    f_max = std::max(f_max, share[i]);
  }
  for (double& f : share) f = f_max > 0 ? f / f_max : 0.0;
  return share;
}

void PrintStops(const std::string& style, const CircleWalk& w) {
  if (std::getenv("TP_STEER_TRACE") == nullptr) return;
  std::printf("%s: largest deceleration %.2f m/s^2, handle error max %.3f m\n", style.c_str(), w.max_decel,
              w.max_handle_error);
  for (const Stop& st : w.stops) {
    std::printf("%s stop t=%.2f s=%.2f %.2f s%s\n", style.c_str(), st.t, st.s, st.duration_s,
                st.in_circle ? " (circle)" : "");
    for (int i = 0; i < kPlatformWheels; ++i) {
      std::printf("  wheel %d measured %+.2f commanded %+.2f share %.2f\n", i, st.measured[i],
                  st.commanded[i], st.share[i]);
    }
  }
}

constexpr double kROpt = 0.42;  // the arms' radius of best manipulability (FakeArms, haptic_arm.yaml)

// The cycle's input from the walking operator: his hands hold the handles where his torso carries
// them (positions in his torso frame as in config/master_sim.yaml), seen from the simulated platform.
CycleInput OperatorInput(const Walker& walker, const PlatformSim& sim, const ArmMounting& mounting,
                         const WheelArray& measured, double dt) {
  const Vector2d p_OLh(0.37, 0.25), p_ORh(0.37, -0.25), p_OSl(0.0, 0.19), p_OSr(0.0, -0.19);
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
  return in;
}

// The cycle's setpoints to the simulated wheel modules over the wheel CAN protocol, one step.
void DriveModules(const CycleOutput& out, uint8_t* counter, PlatformSim* sim,
                  std::vector<CanFrame>* status, double dt) {
  for (int i = 0; i < kPlatformWheels; ++i) {
    wheelcan::Setpoint s;
    s.angle = out.wheels.angle[i];
    s.speed = out.wheels.speed[i];
    s.enable = true;
    s.counter = *counter;
    sim->OnFrame(wheelcan::EncodeSetpoint(i, s));
  }
  sim->OnFrame(wheelcan::EncodeSync((*counter)++));
  status->clear();
  sim->Step(dt, status);
}

// TP_STEER_CSV=DIR: every cycle of the walk to DIR/steer_<style>.csv (for looking into a stop).
FILE* OpenTrace(const std::string& style) {
  const char* dir = std::getenv("TP_STEER_CSV");
  if (dir == nullptr) return nullptr;
  FILE* f = std::fopen((std::string(dir) + "/steer_" + style + ".csv").c_str(), "w");
  if (f == nullptr) return nullptr;
  std::fprintf(f, "t,s,circle,walk_speed,vdx,vdy,vdz,vcx,vcy,vcz,wait,braking,gate,target_error");
  for (int i = 0; i < kPlatformWheels; ++i) std::fprintf(f, ",cmd%d,meas%d,speed%d", i, i, i);
  std::fprintf(f, "\n");
  return f;
}

void TraceCycle(FILE* f, double t, const Walker& walker, bool in_circle, const CycleOutput& out,
                const WheelArray& measured) {
  if (f == nullptr) return;
  std::fprintf(f, "%.4f,%.4f,%d,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d", t, walker.s(), in_circle,
               walker.speed(), out.v_des.x(), out.v_des.y(), out.v_des.z(), out.wheels.v_cmd.x(),
               out.wheels.v_cmd.y(), out.wheels.v_cmd.z(), out.wheels.steering_wait);
  std::fprintf(f, ",%d,%d,%.4f", out.wheels.braking, out.wheels.gate_wheel, std::hypot(out.target.x, out.target.y));
  for (int i = 0; i < kPlatformWheels; ++i) {
    std::fprintf(f, ",%.4f,%.4f,%.4f", out.wheels.angle[i], measured[i], out.wheels.speed[i]);
  }
  std::fprintf(f, "\n");
}

// `vary` changes the shipped steering settings (the variants the tests compare with).
CircleWalk WalkThePath(const std::string& style, Part part = Part::kCircle,
                       const std::function<void(SteeringConfig*)>& vary = {}) {
  const Scenario scenario = LoadScenarioFile(RootFile("config/scenarios/paper_path.yaml"));
  const WalkPlan plan(scenario, WalkStylePreset(style), 1);
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadFile(RootFile("config/platform.yaml")));
  if (vary) vary(&cfg.cycle.steering);
  PlatformCycle cycle(cfg.geometry, cfg.cycle);
  const ArmMounting mounting = SymmetricMounting(cfg.fallback_d_P, cfg.fallback_n_P);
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
  WheelArray angle_at_stop{}, angle_prev{}, commanded_prev{};
  Vector3d v_prev = Vector3d::Zero();
  Stop stop;
  FILE* trace = OpenTrace(style);
  uint8_t counter = 0;
  std::vector<CanFrame> status;
  for (double t = 0; !walker.done() && t < 300; t += dt) {
    walker.Step(dt, 1.0);
    const bool in_circle = plan.At(walker.s()).face;
    const CycleOutput out = cycle.Update(OperatorInput(walker, sim, mounting, measured, dt));
    DriveModules(out, &counter, &sim, &status, dt);
    for (int i = 0; i < kPlatformWheels; ++i) {
      angle_prev[i] = measured[i];
      measured[i] = sim.wheel_angle(i);
      r.max_steer_angle = std::max({r.max_steer_angle, std::abs(measured[i]), std::abs(out.wheels.angle[i])});
    }
    TraceCycle(trace, t, walker, in_circle, out, measured);
    const Vector3d v_before = v_prev;
    if (t > 0) {
      r.max_decel = std::max(r.max_decel, (v_prev.head<2>().norm() - out.wheels.v_cmd.head<2>().norm()) / dt);
    }
    const WheelArray commanded_before = commanded_prev;
    v_prev = out.wheels.v_cmd;
    commanded_prev = out.wheels.angle;
    if (part == Part::kCircle && !in_circle) continue;
    r.circle_s += dt;
    r.max_handle_error = std::max(r.max_handle_error, std::hypot(out.target.x, out.target.y));
    // A stop: the commanded motion of the fastest wheel below 1 cm/s while the operator walks.
    double wheel_speed = 0;
    for (double v : out.wheels.speed) wheel_speed = std::max(wheel_speed, std::abs(v));
    const bool stopped = wheel_speed < 0.01 && walker.speed() > 0.05;
    if (stopped && stop_s == 0) {
      angle_at_stop = angle_prev;
      stop = Stop{t, walker.s(), 0, in_circle, angle_prev, commanded_before, Shares(cfg.geometry, v_before)};
    }
    if (stopped && stop_s < 0.2 && stop_s + dt >= 0.2) ++r.long_stops;
    if (!stopped && stop_s > 0.2) {
      stop.duration_s = stop_s;
      r.stops.push_back(stop);
    }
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
  if (trace) std::fclose(trace);
  return r;
}

// The steering before issue 20: no wheel turned round on the way, every steering error counting
// in full at any speed.
void SteeringOfBefore(SteeringConfig* c) {
  c->flip_share = 0;
  c->align_speed = 0;
}

TEST(SteeringCircle, TheExperiencedOperatorsCircleNeedsNoStopAtRest) {
  const double range = LoadPlatformNodeConfig(ConfigNode::Empty()).geometry.steer_angle_max;
  const CircleWalk w = WalkThePath("experienced");
  EXPECT_GT(w.circle_s, 10.0);  // the circle was walked
  EXPECT_EQ(w.rest_turn_rounds, 0);
  EXPECT_LE(w.longest_stop_s, 0.2);
  EXPECT_LE(w.max_steer_angle, range + 1e-6);  // never past the steering range
  EXPECT_LT(w.max_handle_error, 0.2);          // the platform kept up
  RecordProperty("longest_stop_s", std::to_string(w.longest_stop_s));
}

// ... and the test can fail: with the steering of before the same circle stops the platform to
// turn wheels round, as the demo did.
TEST(SteeringCircle, WithTheSteeringOfBeforeTheCircleStopsThePlatform) {
  const CircleWalk w = WalkThePath("experienced", Part::kCircle, SteeringOfBefore);
  EXPECT_GT(w.longest_stop_s, 0.2);
  EXPECT_GT(w.long_stops, 0);
  RecordProperty("longest_stop_s", std::to_string(w.longest_stop_s));
}

// The whole paper path (straight, arcs, zig-zag, circle, into E), both operators: the platform
// never stops for more than 0.2 s while the operator walks (issue 20's target), turns no wheel
// round at rest and keeps within the steering range. In the unexperienced operator's circle the
// instantaneous centre loops round the wheels with every weave, so wheels must turn round that
// are not light for the whole second it takes; they slow the platform (steering.align_speed)
// instead of stopping it.
class SteeringPath : public ::testing::TestWithParam<const char*> {};

TEST_P(SteeringPath, TheWholePathNeedsNoStopLongerThanAFifthOfASecond) {
  const double range = LoadPlatformNodeConfig(ConfigNode::Empty()).geometry.steer_angle_max;
  const CircleWalk w = WalkThePath(GetParam(), Part::kWholePath);
  PrintStops(GetParam(), w);
  EXPECT_GT(w.circle_s, 60.0);  // the path was walked
  EXPECT_LE(w.longest_stop_s, 0.2);
  EXPECT_EQ(w.long_stops, 0);
  EXPECT_EQ(w.rest_turn_rounds, 0);
  EXPECT_LE(w.max_steer_angle, range + 1e-6);
  // The platform's largest lag, 0.57 m in the unexperienced walk: at the circle's end, where one
  // wheel comes out of the weave driving the other way from the rest and turns round at speed
  // when it reaches the end of its range (docs/demo_history.md, session 18).
  EXPECT_LT(w.max_handle_error, 0.6);
  RecordProperty("longest_stop_s", std::to_string(w.longest_stop_s));
  RecordProperty("max_handle_error_m", std::to_string(w.max_handle_error));
}

INSTANTIATE_TEST_SUITE_P(BothOperators, SteeringPath, ::testing::Values("unexperienced", "experienced"));

// ... and the test can fail: with every steering error counting in full at any speed (the gate of
// before) the unexperienced operator's walk stops the platform (6 stops of up to 0.82 s).
TEST(SteeringPath, WithTheGateOfBeforeTheUnexperiencedOperatorWaits) {
  const CircleWalk w = WalkThePath("unexperienced", Part::kWholePath,
                                   [](SteeringConfig* c) { c->align_speed = 0; });
  PrintStops("unexperienced, gate of before", w);
  EXPECT_GT(w.longest_stop_s, 0.2);
  EXPECT_GE(w.long_stops, 3);
  RecordProperty("longest_stop_s", std::to_string(w.longest_stop_s));
  RecordProperty("long_stops", std::to_string(w.long_stops));
}

}  // namespace
}  // namespace tp
