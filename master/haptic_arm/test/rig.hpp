#pragma once
// Closed-loop test rig: the controller drives the ArmSim mechanics (the same library tp-master-sim
// uses) in simulated time at 1 kHz, with one cycle of sensor/command delay. The platform pose we
// feed is the truth; the operator's wrench is given in W.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.hpp"
#include "master/arm_sim/arm_sim.hpp"
#include "master/haptic_arm/controller.hpp"

namespace tp::arm_testing {

struct Rig {
  explicit Rig(const std::string& side = "left", ArmSimConfig sim_config = {})
      : cfg(LoadHapticArmConfig(ConfigNode::Empty(), side)),
        ctl(cfg),
        sim(sim_config, cfg.model, 7) {
    platform.x = 1.0;
    platform.y = -0.5;
    platform.psi = 0.5;
  }

  // The true pose of the arm base in W (from the platform pose we publish: it is the truth here).
  Eigen::Isometry3d X_WN() const {
    return PlanarPose(platform.x, platform.y, platform.psi) * cfg.mounting.X_PN();
  }
  Eigen::Vector3d p_WE_true() const { return X_WN() * sim.p_NE_N(); }
  Eigen::Matrix3d R_WE_true() const { return X_WN().linear() * sim.R_NE(); }

  // One cycle = Prepare (messages as the node would see them), ctl.Update, Finish (command to
  // the mechanics, which then advance by dt). Step() does all three.
  void Prepare(ControllerInput* in) {
    if (sensor_on) {
      sim.FillSensor(&sensor);
      sensor_age = 0;
    } else {
      sensor_age += dt;
    }
    in->dt_s = dt;
    in->sensor = &sensor;
    in->sensor_age_s = sensor_age;
    // Messages: a stale stream keeps its last content and ages.
    if (platform_on) {
      platform_msg = platform;
      platform_age = 0;
    } else {
      platform_age += dt;
    }
    in->platform = &platform_msg;
    in->platform_age_s = platform_age;
    if (feedback_on) {
      feedback_msg = feedback;
      feedback_age = 0;
      feedback_sent = true;
    } else {
      feedback_age += dt;
    }
    if (feedback_sent) {
      in->feedback = &feedback_msg;
      in->feedback_age_s = feedback_age;
    }
    in->estop = estop;
    in->estop_released = estop_released;
    q_before = Eigen::Map<const Vector7d>(out.command.q_ref);
  }
  void Finish() {
    const Vector7d q_cmd = Eigen::Map<const Vector7d>(out.command.q_ref);
    all_finite = all_finite && q_cmd.allFinite();
    if (out.command.enable && steps > 0) {
      max_step = max_step.cwiseMax((q_cmd - q_before).cwiseAbs().cwiseQuotient(cfg.model.qd_max * dt));
    }
    seen_flags |= out.state.flags;
    sim.ApplyCommand(out.command);
    // Platform motion (the truth, accelerating at most platform_accel) and the operator's wrench,
    // given in W, seen in N.
    auto approach = [&](double* v, double target, double a) {
      *v += std::clamp(target - *v, -a * dt, a * dt);
    };
    approach(&platform.vx, platform_v_target.x(), platform_accel);
    approach(&platform.vy, platform_v_target.y(), platform_accel);
    approach(&platform.psi_dot, platform_v_target.z(), platform_accel);
    platform.x += platform.vx * dt;
    platform.y += platform.vy * dt;
    platform.psi += platform.psi_dot * dt;
    const Eigen::Matrix3d R_NW = X_WN().linear().transpose();
    sim.Step(dt, R_NW * f_hand_W, R_NW * tau_hand_W);
    ++steps;
  }
  void Step() {
    ControllerInput in;
    Prepare(&in);
    ctl.Update(in, &out);
    Finish();
  }
  void Run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds / dt));
    for (int i = 0; i < n; ++i) Step();
  }
  void StartRunning() {
    Run(cfg.sensor.tare_duration_s + 0.05);
    EXPECT_EQ(ctl.mode(), ArmMode::kRunning);
    seen_flags = 0;
    max_step.setZero();
  }

  HapticArmConfig cfg;
  HapticArmController ctl;
  ArmSim sim;
  const double dt = 0.001;
  haptic_sensor_t sensor{};
  double sensor_age = 0;
  bool sensor_on = true;
  platform_state_t platform{}, platform_msg{};
  Eigen::Vector3d platform_v_target = Eigen::Vector3d::Zero();  // vx, vy, psi_dot
  double platform_accel = 1.0;  // [m/s^2], [rad/s^2]
  bool platform_on = true;
  double platform_age = 0;
  wrench_t feedback{}, feedback_msg{};
  bool feedback_on = false, feedback_sent = false;
  double feedback_age = 0;
  bool estop = false;
  bool estop_released = false;  // with estop: released, waiting for an enable
  Eigen::Vector3d f_hand_W = Eigen::Vector3d::Zero(), tau_hand_W = Eigen::Vector3d::Zero();
  ControllerOutput out;
  int32_t seen_flags = 0;
  Vector7d max_step = Vector7d::Zero();  // largest |dq_ref| per cycle in units of qd_max * dt
  int64_t steps = 0;
  bool all_finite = true;
  Vector7d q_before = Vector7d::Zero();
};

}  // namespace tp::arm_testing
