#pragma once
// A remote robot without dynamics: every joint and the base follow their references exactly,
// shaped by the model's speed and acceleration limits (TrackStep, StopStep,
// LimitPlanarVelocity), the hands are placed by forward kinematics, nothing is touched (zero
// wrenches) and the objects stay where they were given. The second implementation of RemoteRobot:
// tests of the safety logic run on it beside the Bullet simulation, and a stack can run on it
// (`backend: kinematic` in config/remote_sim.yaml) where physics is not the point.
#include <vector>

#include "teleoperator/remote_model/remote_robot.hpp"

namespace tp::remote {

struct KinematicRobotStart {
  double x = 0, y = 0, psi = 0;      // X_W'B at start
  std::vector<ObjectState> objects;  // reported as they are, never moved
};

class KinematicRobot : public RemoteRobot {
 public:
  KinematicRobot(const RemoteRobotModel& model, double period_s, KinematicRobotStart start = {});

  void CommandArm(Side side, const ArmCommand& command) override;
  void StopArm(Side side) override;
  void CommandBase(const PlanarVelocity& v_W) override;
  void StopBase() override;
  void Step() override;

  double time() const override { return time_; }
  double period_s() const override { return period_s_; }
  const RemoteRobotModel& model() const override { return model_; }
  const ArmState& arm(Side side) const override { return arms_[Index(side)]; }
  const BaseState& base() const override { return base_; }
  const std::vector<ObjectState>& objects() const override { return objects_; }
  int64_t slip_events() const override { return 0; }

 private:
  void StepArm(Side side);
  void StepBase();
  void PlaceHand(Side side);

  RemoteRobotModel model_;
  double period_s_;
  double time_ = 0;
  ArmState arms_[2];
  ArmCommand commands_[2];
  bool arm_commanded_[2] = {false, false};
  BaseState base_;
  PlanarVelocity base_command_;
  std::vector<ObjectState> objects_;
};

}  // namespace tp::remote
