#pragma once
// Kinematics of one arm of the remote mobile teleoperator: a ViSHaRD7-like arm (paper Sec. 3.1,
// Fig. 3): a linear z axis (q1, in metres), two SCARA joints q2, q3 with links l2, l3, and a wrist
// q4..q7 whose axes meet in the hand point H. In the arm base frame A (axes parallel to the remote
// base B, origin at the mount):
//   p_AH = (l2 cos q2 + l3 cos(q2 + q3),  l2 sin q2 + l3 sin(q2 + q3),  q1)
//   R_AH = Rz(q2 + q3 + q4) Ry(q5) Rz(q6) Rx(q7)
// Joint axes: q1 along z_A, q2, q3, q4 about z, q5 about y, q6 about z, q7 about x. The SCARA plane
// lies `wrist_drop` above H (a vertical wrist link, like l4v of the ViSHaRD7); it does not move H.
// The inverse function is the paper's (Sec. 4.1.1): q1 = z, SCARA by eq. (5)-(6) for the chosen
// elbow side, q4 = q4_0 - (q2 + q3), and the wrist from yzx Euler angles (eq. 8-10, here with
// q6 = beta, so q = 0 is not a wrist singularity). Allocation free, never throws.
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tp::remote {

inline constexpr int kArmDofs = 7;
using ArmVector = Eigen::Matrix<double, 7, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, 7>;

struct ArmKinematics {
  double l2 = 0.35, l3 = 0.35;  // SCARA link lengths [m]
  double wrist_drop = 0.20;     // height of the SCARA plane above H [m] (geometry only)
  double q4_0 = 0.0;            // wrist yaw q2 + q3 + q4 kept by the inverse function [rad]
  int elbow = 1;                // sign of q3 chosen by the inverse function (+1: elbow right of A->H seen from above)
  double reach_min = 0.10;      // admissible distance of H from the q2 axis [m] (keeps off x = y = 0)
  double reach_max = 0.68;      // (keeps off the stretched singularity, < l2 + l3)
  double wrist_beta_max = 80.0 * M_PI / 180;  // |q6| bound the inverse function clamps to [rad]
  ArmVector q_min = ArmVector::Zero();  // joint limits (q1 [m], others [rad])
  ArmVector q_max = ArmVector::Zero();
  ArmVector qd_max = ArmVector::Zero();   // speed limits [m/s, rad/s]
  ArmVector qdd_max = ArmVector::Zero();  // acceleration limits [m/s^2, rad/s^2]
};

// Flags of the inverse function (bit set).
enum ArmIkFlag : uint32_t {
  kArmIkReachClamped = 1u << 0,   // target closer than reach_min or farther than reach_max
  kArmIkJointClamped = 1u << 1,   // a joint limit bounded the result
  kArmIkWristSingular = 1u << 2,  // |beta| exceeded wrist_beta_max (near cos(beta) = 0)
  kArmIkBadInput = 1u << 3,       // non-finite target; the result is q_near
};

struct ArmIkResult {
  ArmVector q = ArmVector::Zero();
  uint32_t flags = 0;
};

// Hand pose X_AH at joint positions q.
Eigen::Isometry3d ArmForwardKinematics(const ArmKinematics& k, const ArmVector& q);

// Geometric Jacobian in A: rows 0-2 linear velocity of H, rows 3-5 angular velocity of H, in A.
ArmJacobian ArmGeometricJacobian(const ArmKinematics& k, const ArmVector& q);

// Inverse function for a hand pose in A. q_near (usually the previous reference) picks the 2 pi
// branch of q4, q5 and q7 and the Euler angles in the wrist singularity. Inadmissible targets are
// clamped (reach radially, joints to their limits) and flagged. Never NaN.
ArmIkResult ArmInverseKinematics(const ArmKinematics& k, const Eigen::Isometry3d& X_AH,
                                 const ArmVector& q_near);

// Joint velocities that give the hand twist (v_AH_A, w_AH_A) at q under the inverse function's
// constraint qd4 = -(qd2 + qd3). Near singular configurations the singular directions get zero
// rate and *singular (if given) is set.
ArmVector ArmJointVelocities(const ArmKinematics& k, const ArmVector& q,
                             const Eigen::Vector3d& v_AH_A, const Eigen::Vector3d& w_AH_A,
                             bool* singular = nullptr);

// yzx Euler angles (a, b, c) with R = Ry(a) Rz(b) Rx(c), b in [-pi/2, pi/2]. In the singularity
// (cos b ~ 0) a is taken from a_hint.
Eigen::Vector3d EulerYzx(const Eigen::Matrix3d& R, double a_hint);

// The representative of angle a (mod 2 pi) nearest to `near` within [lo, hi]; if none lies in
// the range, the nearer bound.
double NearestBranch(double a, double near, double lo, double hi);

}  // namespace tp::remote
