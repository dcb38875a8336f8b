#include "common/platform/platform_cycle.hpp"

#include <algorithm>

#include "tp/platform_target_t.hpp"

namespace tp {
namespace {

SteeringConfig WithAcceleration(SteeringConfig c, double accel_max) {
  c.accel_max = accel_max;
  return c;
}

}  // namespace

PlatformCycle::PlatformCycle(const WheelGeometry& geometry, const PlatformCycleConfig& config)
    : c_(config),
      kappa_(config.kappa > 0 ? config.kappa : DefaultKappa(geometry)),
      steering_(geometry, kappa_, WithAcceleration(config.steering, config.controller.accel_max)) {}

void PlatformCycle::Reset(const WheelArray& measured_angle) {
  steering_.Reset(measured_angle);
  v_prev_.setZero();
  v_des_prev_.setZero();
  pose_rate_.setZero();
}

CycleOutput PlatformCycle::Update(const CycleInput& in) {
  CycleOutput out;
  out.strategy_used = c_.strategy;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (in.handles_valid) {
    v = FollowHandles(in, &out);
  } else {
    pose_rate_.setZero();
  }
  if (in.stop) v.setZero();
  const ControllerConfig& k = c_.controller;
  v = LimitVelocity(v, k.speed_max, k.yaw_rate_max, &out.velocity_limited);
  // The demand changes at the controller's acceleration from the last demand, whatever the wheels
  // realised of it: while they turn (the realised velocity held back) it keeps pointing where the
  // handles go, so the wheels turn towards it at once, and the steering takes it up at the same
  // acceleration once they are round (SteeringConfig::accel_max). Stepping from the realised
  // velocity instead keeps the demand next to it, small and pointing where the platform went,
  // and the wheels chase it round. A controlled stop brakes from the realised velocity.
  v = LimitAcceleration(v, in.stop ? v_prev_ : v_des_prev_, in.dt,
                        in.stop ? k.stop_decel : k.accel_max,
                        in.stop ? k.stop_yaw_decel : k.yaw_accel_max, &out.acceleration_limited);
  out.v_des = v;
  v_des_prev_ = v;
  out.wheels = steering_.Update(v, in.measured_angle, in.dt);
  v_prev_ = out.wheels.v_cmd;
  return out;
}

void PlatformCycle::EffectiveHandles(const CycleInput& in, CycleOutput* out) const {
  out->p_PL_eff = in.p_PL;
  out->p_PR_eff = in.p_PR;
  if (c_.strategy != Strategy::kArmWorkspace) return;
  if (in.operator_valid) {  // Fig. 10b
    out->p_PL_eff = EffectiveHandle(in.p_PL, in.p_PSl, in.forward, c_.arm_workspace, nullptr);
    out->p_PR_eff = EffectiveHandle(in.p_PR, in.p_PSr, in.forward, c_.arm_workspace, nullptr);
  } else {
    out->target_flags |= platform_target_t::FLAG_NO_OPERATOR;
    out->strategy_used = Strategy::kManipulability;
  }
}

Eigen::Vector3d PlatformCycle::FollowHandles(const CycleInput& in, CycleOutput* out) {
  EffectiveHandles(in, out);
  out->target = OptimalRelativePose(out->p_PL_eff, out->p_PR_eff, in.mounting, in.r_opt,
                                    c_.optimisation);
  out->target_valid = true;
  out->target_flags |= out->target.flags;
  bool deadband = false;
  Eigen::Vector3d v = PoseToVelocity(Eigen::Vector3d(out->target.x, out->target.y, out->target.psi),
                                     c_.controller, &deadband);
  // The optimal pose moves with the handles (the operator walking): a P-controller alone lags
  // it by v / gain. Its velocity, from the handles' velocities over ground, is fed forward. In
  // the arm-workspace strategy the effective handles move with the operator as the real ones do.
  const Eigen::Vector3d rate =
      in.handle_velocity_valid
          ? OptimalPoseRate(out->p_PL_eff, out->p_PR_eff, in.v_PL, in.v_PR, in.mounting, in.r_opt,
                            c_.optimisation)
          : Eigen::Vector3d::Zero();
  const double tau = c_.controller.feedforward_time_constant;
  pose_rate_ += (tau > 0 ? std::min(1.0, in.dt / tau) : 1.0) * (rate - pose_rate_);
  out->feedforward = c_.controller.feedforward * pose_rate_;
  v += out->feedforward;
  if (Eigen::Vector3d(v.x(), v.y(), v.z() / kappa_).norm() < c_.controller.min_speed) {
    v.setZero();
    deadband = true;
  }
  if (deadband) out->target_flags |= platform_target_t::FLAG_DEADBAND;
  return v;
}

}  // namespace tp
