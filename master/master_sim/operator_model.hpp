#pragma once
// The simulated human operator: walks the scenario (Walker), holds both handles with a spring and
// damper between where the hands want to be and where the handles are, keeps the hand targets
// inside the human arm workspace around each shoulder (Sec. 4.3.3, Fig. 10a), waits for the
// handles when they lag, and works the grip trigger.
//
// Frames: W room, O torso (x forward, y left, z up; its origin is the tracked torso target), E the
// handle. Hand targets are given in O.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "common/scenario/scenario.hpp"
#include "master/master_sim/walk.hpp"

namespace tp {

// Human arm workspace, Fig. 10a: at shoulder height a semicircle in front of the shoulder; here a
// half ball: distance from the shoulder within [reach_min_m, reach_max_m] and not more than
// behind_m behind the shoulder's frontal plane.
struct ArmReach {
  double reach_max_m = 0.65;
  double reach_min_m = 0.15;
  double behind_m = 0.05;
};

// The nearest point of the arm workspace of the shoulder at p_OS_O to the target p_OH_O (both in O).
// *clamped (optional) tells whether the target was outside.
Eigen::Vector3d ClampToArmWorkspace(const ArmReach& reach, const Eigen::Vector3d& p_OS_O,
                                    const Eigen::Vector3d& p_OH_O, bool* clamped = nullptr);
bool InArmWorkspace(const ArmReach& reach, const Eigen::Vector3d& p_OS_O,
                    const Eigen::Vector3d& p_OH_O, double tolerance_m = 1e-9);

struct OperatorConfig {
  double torso_height_m = 1.30;                  // height of the torso target above the floor
  Eigen::Vector3d p_OSl_O{0.0, 0.19, 0.15};      // shoulders (as tp-tracking's body model)
  Eigen::Vector3d p_OSr_O{0.0, -0.19, 0.15};
  Eigen::Vector3d p_OHd_O{0.0, 0.0, 0.40};       // head target
  Eigen::Vector3d p_OLh_O{0.37, 0.25, -0.35};    // where the left hand holds its handle
  Eigen::Vector3d p_ORh_O{0.37, -0.25, -0.35};
  ArmReach reach;
  double hand_stiffness_N_m = 400.0;             // hand spring-damper, per axis
  double hand_damping_Ns_m = 40.0;
  double hand_force_max_N = 80.0;                // what one hand pushes at most
  double wrist_stiffness_Nm_rad = 6.0;
  double wrist_damping_Nms_rad = 0.2;
  double wrist_torque_max_Nm = 3.0;
  double squeeze_m = 0.015;                      // with the grip closed the hands aim this much
                                                 // closer together (along y_O): the operator
                                                 // presses a carried object between the handles
  double wait_error_start_m = 0.08;              // hand-handle distance at which walking slows
  double wait_error_stop_m = 0.20;               // ... and at which it stops
  WalkStyle style;                               // preset plus overrides
};

// Reads the `operator` section; `style_name` picks the preset that `operator.style` overrides
// (keys: torso_height_m, p_OSl_O, p_OSr_O, p_OHd_O, p_OLh_O, p_ORh_O, reach.{reach_max_m,
// reach_min_m, behind_m}, hand_*, wrist_*, squeeze_m, wait_error_*, style.<WalkStyle members>).
OperatorConfig LoadOperatorConfig(const ConfigNode& node, const std::string& style_name);

// Spring-damper of one hand on its handle: f = K (p_des - p) + D (v_des - v), the same for the
// orientation (rotation vector of R_des R^T), both clamped to the configured maxima. In W.
struct HandWrench {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();    // force of the hand on the handle [N]
  Eigen::Vector3d tau_W = Eigen::Vector3d::Zero();  // torque [N m]
  bool force_limited = false;
};
HandWrench HandSpring(const OperatorConfig& c, const Eigen::Vector3d& p_des_W,
                      const Eigen::Vector3d& v_des_W, const Eigen::Matrix3d& R_des_W,
                      const Eigen::Vector3d& w_des_W, const Eigen::Vector3d& p_WE,
                      const Eigen::Vector3d& v_WE, const Eigen::Matrix3d& R_WE,
                      const Eigen::Vector3d& w_WE);

// The handle as the hand feels it.
struct HandleState {
  Eigen::Vector3d p_WE = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WE = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v_WE = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WE = Eigen::Vector3d::Zero();
};

class OperatorModel {
 public:
  enum class Phase : int8_t { kSettling = 0, kWalking = 1, kHolding = 2, kDone = 3 };

  OperatorModel(const OperatorConfig& config, const Scenario& scenario, uint32_t seed);

  // The torso pose at the start (S, facing the first walking direction).
  Eigen::Isometry3d X_WO() const;
  Eigen::Isometry3d X_WHd() const;  // head target
  Eigen::Vector3d p_WS(int side) const;  // shoulder, side 0 left, 1 right

  // One step of dt [s]: walk (unless settling, holding or stopped), then the hands' wrenches on
  // the handles. `stop` (e-stop) makes the operator stand still, still holding the handles.
  void Step(double dt, const HandleState& left, const HandleState& right, bool stop);

  const HandWrench& wrench(int side) const { return wrench_[side]; }
  const Eigen::Vector3d& p_des_W(int side) const { return p_des_W_[side]; }
  bool out_of_reach(int side) const { return out_of_reach_[side]; }
  double grip() const { return grip_; }
  double speed_scale() const { return speed_scale_; }
  Phase phase() const { return phase_; }
  double time() const { return t_; }
  const Walker& walker() const { return walker_; }
  const WalkPlan& plan() const { return plan_; }
  const OperatorConfig& config() const { return config_; }
  Eigen::Vector3d v_WO() const;

 private:
  // The stages of Step(), in order.
  void AdvanceTime(double dt);  // t_ by a compensated sum
  void Walk(double dt, bool stop);  // the walker in the phase, the phase's transitions
  double UpdateGrip();  // the grip trigger; returns the lift of the hands [m]
  // The hands' targets and wrenches on the handles, and how fast the operator walks on.
  void HoldHandles(const HandleState& left, const HandleState& right, double lift);

  OperatorConfig config_;
  Scenario scenario_;
  WalkPlan plan_;
  Walker walker_;
  Phase phase_ = Phase::kSettling;
  double t_ = 0, t_err_ = 0, hold_until_ = 0;  // t_err_: compensation of the time sum
  double grip_ = 0;
  double speed_scale_ = 1.0;
  bool have_grip_pose_ = false;
  Eigen::Matrix3d R_OE_[2];            // handle orientations in O, taken when the hands grip
  HandWrench wrench_[2];
  Eigen::Vector3d p_des_W_[2];
  bool out_of_reach_[2] = {false, false};
};

}  // namespace tp
