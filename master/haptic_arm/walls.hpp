#pragma once
// Virtual walls at the workspace boundary and the joint limits. They act on the admittance like a
// spring-damper when the reference enters a band of width `margin` inside the admissible set of the
// inverse function (the same bounds InverseKinematics clamps to, see AdmissibleBounds), so the
// operator feels the limit before the hard clamp. Allocation free.
#include <cstdint>

#include <Eigen/Core>

#include "common/kinematics/vishard7.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"

namespace tp {

struct WallWrench {
  Eigen::Vector3d f_N = Eigen::Vector3d::Zero();    // force on the handle reference, in N [N]
  Eigen::Vector3d tau_E = Eigen::Vector3d::Zero();  // torque on the handle reference, in E [N m]
  bool workspace = false;   // a Cartesian workspace wall (r_min, r_max, x_min, z stroke) pushes
  bool joint = false;       // a joint-limit wall pushes (q2/q4 via phi, q3 via r, wrist)
};

// p_NE_N, v_NE_N: reference position/velocity of E relative to N in N. euler: yzx Euler angles of
// the reference orientation in N (continuous with the current joint angles), w_NE_E: its angular
// velocity relative to N in E. A wall only pushes inwards (a damper never pulls into the wall).
WallWrench ComputeWalls(const Vishard7Model& model, const WallConfig& walls,
                        const Eigen::Vector3d& p_NE_N, const Eigen::Vector3d& v_NE_N,
                        const Eigen::Vector3d& euler, const Eigen::Vector3d& w_NE_E);

}  // namespace tp
