#pragma once
// The remote mobile teleoperator as both the simulation and the controllers see it: an
// omnidirectional base B carrying two ViSHaRD7-like arms mounted like the operator's haptic arms
// (bases A_L, A_R at (n_P, -d_P/2) and (n_P, +d_P/2) in B at the base height, axes parallel to B),
// spherical hands H_L, H_R. Loaded from config/remote_robot.yaml (keys documented there).
#include <string>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/arm_kinematics.hpp"
#include "teleoperator/remote_model/motion_limits.hpp"

namespace tp::remote {

enum class Side { kLeft = 0, kRight = 1 };
inline constexpr Side kSides[2] = {Side::kLeft, Side::kRight};
inline int Index(Side s) { return static_cast<int>(s); }
// "LEFT" / "RIGHT" as in channel names.
inline const char* ChannelSide(Side s) { return s == Side::kLeft ? "LEFT" : "RIGHT"; }
inline const char* SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }
inline Side Other(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }
// Parses "left" / "right"; throws ConfigError otherwise.
Side ParseSide(const std::string& name);

struct RemoteRobotModel {
  // Base B: origin on the floor under the base centre, x towards the hands, z up.
  double base_length = 0.6, base_width = 0.6;  // chassis footprint [m]
  double base_top = 0.5;                       // chassis top above the floor [m]
  double base_clearance = 0.02;                // chassis bottom above the floor [m]
  double base_mass = 80.0;                     // chassis without arms [kg]
  PlanarLimits base_limits{1.0, 1.0, 1.5, 2.0};
  double base_max_force = 1500.0;              // drive force limit per axis [N]
  double base_max_torque = 600.0;              // drive yaw torque limit [N m]

  // Mounting (docs/DEVELOPING.md frames): A at (arm_offset, -/+ arm_spacing / 2, mount_height) in B.
  double mount_height = 0.9;   // base height [m]
  double arm_spacing = 0.5;    // d_P [m]
  double arm_offset = 0.15;    // n_P [m]

  ArmKinematics arm[2];        // index Index(Side); differ only in the elbow sign
  ArmVector link_mass = ArmVector::Zero();    // links 1..7 [kg] (link 7 is the hand)
  ArmVector max_effort = ArmVector::Zero();   // joint force/torque limits [N, N m]
  Eigen::Vector3d home_p_AH_left = Eigen::Vector3d(0.45, 0.0, 0.05);  // right mirrors y [m]

  double hand_radius = 0.04;              // spherical hand [m]
  double hand_contact_stiffness = 2.0e4;  // hand surface stiffness [N/m]
  double hand_contact_damping = 200.0;    // [N s/m]
  double hand_friction = 1.0;

  RemoteRobotModel();
  const ArmKinematics& kinematics(Side s) const { return arm[Index(s)]; }
  // Pose of the arm base A in B.
  Eigen::Isometry3d X_BA(Side s) const;
  // Home configuration: the hand at its home position in A, hand frame parallel to A.
  ArmVector HomeConfiguration(Side s) const;
  // The joint reference limits of one arm.
  AxisLimits JointLimits(Side s, int joint) const {
    return AxisLimits{arm[Index(s)].qd_max[joint], arm[Index(s)].qdd_max[joint]};
  }
};

// Reads a robot model from a section laid out like config/remote_robot.yaml. Every value is
// range-checked; throws ConfigError naming file and key.
RemoteRobotModel LoadRemoteRobotModel(const ConfigNode& node);
// Loads a robot file and rejects unknown keys.
RemoteRobotModel LoadRemoteRobotModelFile(const std::string& path);

}  // namespace tp::remote
