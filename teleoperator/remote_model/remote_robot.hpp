#pragma once
// The seam where a remote robot plugs in: commands in, state out, limits, controlled stops. The
// safety logic around it (staleness, e-stop, enable and hold, the state and heartbeat messages)
// is written once, in tp-remote-sim's node (teleoperator/remote_node/remote_node.hpp), for
// every implementation: the Bullet simulation (RemoteSim), the kinematic robot of the tests
// (KinematicRobot), and a real robot's driver (one new file with the class and a factory that
// reads its own section, one line in kRemoteBackends, teleoperator/remote_app/backends.cpp, and
// that section in config/remote_sim.yaml).
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "teleoperator/remote_model/motion_limits.hpp"
#include "teleoperator/remote_model/robot_model.hpp"

namespace tp::remote {

using Wrench = Eigen::Matrix<double, 6, 1>;  // (force [N], torque [N m])

struct ArmCommand {
  ArmVector q = ArmVector::Zero();   // joint position targets (q1 [m], others [rad])
  ArmVector qd = ArmVector::Zero();  // velocity feed-forward
  double grip = 0.0;                 // 0 open .. 1 closed
};

struct ArmState {
  ArmVector q = ArmVector::Zero(), qd = ArmVector::Zero();  // measured
  ArmVector q_ref = ArmVector::Zero(), qd_ref = ArmVector::Zero();  // reference the motors servo to
  Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();   // hand pose in W'
  Wrench wrench_W = Wrench::Zero();  // what the hand exerts on the environment, in W', about H
  double grip = 0.0;
  bool stopping = false;             // in a controlled stop (or holding after it)
  int grasped = -1;                  // index into objects(), -1: none
  Wrench grip_wrench_W = Wrench::Zero();  // grip wrench on the held object (part of wrench_W)
  Wrench slip_wrench_W = Wrench::Zero();  // the grip wrench that made the last slip
  int contact_points = 0;            // manifold points touching the hand
};

struct BaseState {
  double x = 0, y = 0, psi = 0;          // X_W'B
  double vx = 0, vy = 0, psi_dot = 0;    // in W'
  PlanarVelocity v_ref;                  // velocity the drives servo to (after limits)
  bool stopping = false;
};

struct ObjectState {
  std::string name;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  // mesh frame in W'
};

class RemoteRobot {
 public:
  virtual ~RemoteRobot() = default;

  // Joint targets for one arm; the robot moves there within its joint speed and acceleration
  // limits (joints clamped to their limits). Non-finite values are ignored (stop).
  virtual void CommandArm(Side side, const ArmCommand& command) = 0;
  // Controlled stop of one arm: decelerate at the acceleration limits, then hold (power kept,
  // grip unchanged so a held object is not dropped).
  virtual void StopArm(Side side) = 0;
  // Base velocity in W' (vx, vy [m/s], psi_dot [rad/s]), within the drive limits.
  virtual void CommandBase(const PlanarVelocity& v_W) = 0;
  // Controlled stop of the base: decelerate at the limits to zero velocity and hold.
  virtual void StopBase() = 0;
  // Advances by one period (a simulation: one time step; a driver: exchanges one cycle with the
  // hardware). The commands given since the last call apply from here.
  virtual void Step() = 0;

  virtual double time() const = 0;                       // the robot's clock [s]
  virtual double period_s() const = 0;                   // of Step()
  virtual const RemoteRobotModel& model() const = 0;     // geometry and limits
  virtual const ArmState& arm(Side side) const = 0;
  virtual const BaseState& base() const = 0;
  virtual const std::vector<ObjectState>& objects() const = 0;  // what it knows of the objects
  virtual int64_t slip_events() const = 0;               // grasps lost because the object slipped
};

}  // namespace tp::remote
