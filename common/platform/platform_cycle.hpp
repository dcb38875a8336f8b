#pragma once
// One cycle of the platform control chain (section 4.4, Fig. 12): effective handle positions
// (arm-workspace strategy) -> optimal relative pose (eq. 17-22) -> P-controller with dead band,
// plus the optimal pose's own velocity fed forward (not in the paper; controller.feedforward) ->
// velocity and acceleration limiters -> admissible wheel setpoints (eq. 11). Pure computation:
// no I/O, no allocation, no exceptions.
#include <Eigen/Core>

#include "common/platform/controller.hpp"
#include "common/platform/optimisation.hpp"
#include "common/platform/wheel_kinematics.hpp"

namespace tp {

enum class Strategy : int8_t { kManipulability = 0, kArmWorkspace = 1 };  // platform_target_t

struct PlatformCycleConfig {
  Strategy strategy = Strategy::kManipulability;
  OptimisationConfig optimisation;
  ArmWorkspaceConfig arm_workspace;
  ControllerConfig controller;
  SteeringConfig steering;
  double kappa = 0;  // kappa_G of eq. (11) [1/m]; 0: DefaultKappa(geometry)
};

struct CycleInput {
  bool handles_valid = false;          // both handle states fresh
  Eigen::Vector2d p_PL = Eigen::Vector2d::Zero();  // handle positions in P [m]
  Eigen::Vector2d p_PR = Eigen::Vector2d::Zero();
  bool handle_velocity_valid = false;  // v_PL, v_PR usable (the arms knew the platform's motion)
  Eigen::Vector2d v_PL = Eigen::Vector2d::Zero();  // handle velocities over ground (in W), in P [m/s]
  Eigen::Vector2d v_PR = Eigen::Vector2d::Zero();
  ArmMounting mounting;                // arm bases in P
  double r_opt = 0.42;                 // radius of best manipulability [m]
  bool operator_valid = false;         // shoulders known (tracking fresh)
  Eigen::Vector2d p_PSl = Eigen::Vector2d::Zero();  // shoulders in P [m]
  Eigen::Vector2d p_PSr = Eigen::Vector2d::Zero();
  double forward = M_PI;               // torso forward direction in P [rad] (nominally -x_P)
  bool stop = false;                   // controlled stop (e-stop, stale inputs, wheel fault)
  WheelArray measured_angle{};         // steering angles from the wheel modules [rad]
  double dt = 0.004;                   // [s]
};

struct CycleOutput {
  bool target_valid = false;
  OptimalPose target;                  // relative to the current P
  Eigen::Vector2d p_PL_eff = Eigen::Vector2d::Zero();  // effective handle positions in P
  Eigen::Vector2d p_PR_eff = Eigen::Vector2d::Zero();
  Strategy strategy_used = Strategy::kManipulability;
  int32_t target_flags = 0;            // platform_target_t::FLAG_*
  Eigen::Vector3d feedforward = Eigen::Vector3d::Zero();  // the optimal pose's filtered velocity
                                                          // times controller.feedforward, in P
  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();  // after the limiters, before steering
  WheelCommand wheels;                 // setpoints and the velocity they realise (v_cmd)
  bool velocity_limited = false;
  bool acceleration_limited = false;
};

class PlatformCycle {
 public:
  PlatformCycle(const WheelGeometry& geometry, const PlatformCycleConfig& config);
  void Reset(const WheelArray& measured_angle);
  CycleOutput Update(const CycleInput& in);
  const PlatformCycleConfig& config() const { return c_; }
  double kappa() const { return kappa_; }
  const Eigen::Vector3d& v_cmd() const { return v_prev_; }

 private:
  // The handles the optimisation sees: the measured ones, or moved into the operator's inner arm
  // workspace (arm-workspace strategy, Fig. 10b).
  void EffectiveHandles(const CycleInput& in, CycleOutput* out) const;
  // Effective handles -> optimal relative pose (eq. 17-22) -> P-controller with dead band and
  // the pose's velocity fed forward: the desired platform velocity in P, before the limiters.
  Eigen::Vector3d FollowHandles(const CycleInput& in, CycleOutput* out);

  PlatformCycleConfig c_;
  double kappa_;
  SteeringCoordinator steering_;
  Eigen::Vector3d v_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_des_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pose_rate_ = Eigen::Vector3d::Zero();  // low-passed OptimalPoseRate
};

}  // namespace tp
