#include "teleoperator/remote_model/kinematic_robot.hpp"

#include <algorithm>
#include <cmath>

#include "teleoperator/remote_model/arm_kinematics.hpp"

namespace tp::remote {

KinematicRobot::KinematicRobot(const RemoteRobotModel& model, double period_s, KinematicRobotStart start)
    : model_(model), period_s_(period_s), objects_(std::move(start.objects)) {
  base_.x = start.x;
  base_.y = start.y;
  base_.psi = start.psi;
  base_.stopping = true;
  for (Side s : kSides) {
    ArmState& a = arms_[Index(s)];
    a.q = a.q_ref = model_.HomeConfiguration(s);
    a.stopping = true;
    PlaceHand(s);
  }
}

void KinematicRobot::CommandArm(Side side, const ArmCommand& command) {
  const int i = Index(side);
  if (!command.q.allFinite() || !command.qd.allFinite() || !std::isfinite(command.grip)) {
    StopArm(side);
    return;
  }
  commands_[i] = command;
  arm_commanded_[i] = true;
}

void KinematicRobot::StopArm(Side side) { arm_commanded_[Index(side)] = false; }

void KinematicRobot::CommandBase(const PlanarVelocity& v_W) {
  base_command_ = v_W;
  base_.stopping = false;
}

void KinematicRobot::StopBase() {
  base_command_ = PlanarVelocity{};
  base_.stopping = true;
}

void KinematicRobot::StepArm(Side side) {
  const int i = Index(side);
  ArmState& a = arms_[i];
  const ArmKinematics& k = model_.kinematics(side);
  a.stopping = !arm_commanded_[i];
  for (int j = 0; j < kArmDofs; ++j) {
    const AxisLimits lim = model_.JointLimits(side, j);
    double q = a.q_ref[j], v = a.qd_ref[j];
    if (a.stopping) {
      StopStep(lim, period_s_, &q, &v);
    } else {
      TrackStep(std::clamp(commands_[i].q[j], k.q_min[j], k.q_max[j]), commands_[i].qd[j], lim, period_s_, &q, &v);
    }
    if (q < k.q_min[j] || q > k.q_max[j]) {  // at a joint limit: stop there
      q = std::clamp(q, k.q_min[j], k.q_max[j]);
      v = 0;
    }
    a.q_ref[j] = q;
    a.qd_ref[j] = v;
  }
  a.q = a.q_ref;  // an ideal servo
  a.qd = a.qd_ref;
  if (!a.stopping) a.grip = std::clamp(commands_[i].grip, 0.0, 1.0);
  PlaceHand(side);
}

void KinematicRobot::StepBase() {
  const PlanarVelocity now{base_.vx, base_.vy, base_.psi_dot};
  const PlanarVelocity v = LimitPlanarVelocity(base_command_, now, model_.base_limits, period_s_);
  base_.v_ref = v;
  base_.vx = v.vx;
  base_.vy = v.vy;
  base_.psi_dot = v.psi_dot;
  base_.x += v.vx * period_s_;
  base_.y += v.vy * period_s_;
  base_.psi += v.psi_dot * period_s_;
}

void KinematicRobot::PlaceHand(Side side) {
  const Eigen::Isometry3d X_WB = Eigen::Translation3d(base_.x, base_.y, 0.0) *
                                 Eigen::AngleAxisd(base_.psi, Eigen::Vector3d::UnitZ());
  ArmState& a = arms_[Index(side)];
  a.X_WH = X_WB * model_.X_BA(side) * ArmForwardKinematics(model_.kinematics(side), a.q);
}

void KinematicRobot::Step() {
  StepBase();
  for (Side s : kSides) StepArm(s);
  time_ += period_s_;
}

}  // namespace tp::remote
