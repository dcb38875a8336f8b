#pragma once
// ViSHaRD7 kinematics (paper Sec. 3.1, 4.1.1, 4.3.1): the model (Table 1, Table 2), forward
// kinematics of all seven joints, the decoupled inverse function on position and velocity level
// (eq. 4-10), the SCARA Jacobian (eq. 12), the speed-scaled Jacobian (eq. 13-16) and its smallest
// singular value as manipulability, and r_opt (Fig. 8) computed from the limits.
//
// Conventions (our reading of Fig. 3; see README in master/haptic_arm):
//  - q1 is the linear-axis motor angle [rad]; the handle height is z_NE = lead/(2 pi) q1 (eq. 4),
//    so q1 = 0 puts the handle at the height of the base frame N.
//  - q2, q3: SCARA about z_N. q3 is eq. (6) taken modulo 2 pi into (-pi, 0], so that q = 0 is the
//    stretched reference configuration of Fig. 3 and the working elbow has q3 < 0.
//  - q2 + q3 + q4 - q4_0 is the yaw of the wrist base; the inverse function sets
//    q4 = q4_0 - (q2 + q3), so the wrist base stays parallel to N (decoupling, Sec. 4.1.1).
//  - The wrist joints 5, 6, 7 rotate about y, -z, x of the wrist base; with the decoupling
//    R_NE = Ry(alpha) Rz(beta) Rx(gamma) (yzx Euler angles, eq. 7) and q5 = alpha,
//    q6 = pi/2 - beta, q7 = gamma (eq. 8-10). q6 = 0 is the wrist singularity (axes 5 and 7
//    collinear, cos(beta) = 0).
//  - E, the handle frame, sits where the axes of joints 4-7 intersect; it is also the force/torque
//    sensor frame. Its position depends on q1, q2, q3 only.
// Everything here is allocation free and never throws; the model is read from a file by
// LoadVishard7Model (common/config/model_config.hpp).
#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tp {

using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix67d = Eigen::Matrix<double, 6, 7>;

// Constant model of one ViSHaRD7 arm. Defaults: Table 1 and Table 2 of the paper; joint limits
// and speed limits chosen as documented in config/haptic_arm.yaml.
struct Vishard7Model {
  // Table 1 link lengths [m]. l1 is the stroke of the linear axis; l4h, l4v, l5, l6, l7 shape the
  // wrist and place the joint frames but do not move E (the wrist axes intersect at E).
  double l1 = 0.6, l2 = 0.35, l3 = 0.35, l4h = 0.2155, l4v = 0.3411, l5 = 0.082, l6 = 0.2155,
         l7 = 0.0654;
  double lead_m_per_rev = 0.01;  // spindle lead of the linear axis, eq. (4)
  double q4_0 = 0.0;             // decoupling constant of eq. q4 = q4_0 - (q2 + q3) [rad]

  // Joint limits. q1 in motor radians (+-l1/2 of stroke), the rest in joint radians.
  Vector7d q_min = (Vector7d() << -0.3 * 2 * M_PI / 0.01, -95.0 * M_PI / 180, -165.0 * M_PI / 180,
                    -95.0 * M_PI / 180, -2 * M_PI, 30.0 * M_PI / 180, -2 * M_PI)
                       .finished();
  Vector7d q_max = (Vector7d() << 0.3 * 2 * M_PI / 0.01, M_PI, -10.0 * M_PI / 180, M_PI, 2 * M_PI,
                    150.0 * M_PI / 180, 2 * M_PI)
                       .finished();
  // Joint speed limits [rad/s]. q1: 5370 rpm (0.895 m/s, Sec. 3.1). q2/q3: ratio 1.61 gives
  // r_opt = 0.42 m (Fig. 8) and sigma_min(r_opt) = 1.10 m/s (Table 2, horizontal speed).
  // q5..q7: Table 2 rotational speeds (pitch, yaw, roll) of the inverse-function-controlled device.
  Vector7d qd_max = (Vector7d() << 5370.0 * 2 * M_PI / 60, 3.7, 5.95, 10.0, 4.3, 4.3, 8.9).finished();
  // Joint acceleration limits [rad/s^2]. q1: 9.2 m/s^2; q2/q3 in the same ratio as the speeds so
  // the scaled-Jacobian acceleration at r_opt is Table 2's 13.5 m/s^2; q5..q7: Table 2.
  Vector7d qdd_max =
      (Vector7d() << 9.2 * 2 * M_PI / 0.01, 45.5, 73.2, 120.0, 183.0, 183.0, 318.0).finished();

  // Cartesian workspace in N: the half cylinder x_N >= x_min (radius ~0.7 m, Sec. 3.1), with an
  // inner radius that keeps away from the x = y = 0 singularity. Intersected with the joint limits.
  double r_min = 0.10, r_max = 0.69, x_min = 0.0;

  // Table 2 peak values (the device can render at most these).
  double force_horizontal_max = 155.0, force_vertical_max = 533.0;   // [N]
  double torque_pitch_yaw_max = 11.0, torque_roll_max = 4.8;         // [N m]
  double v_horizontal_max = 1.1, v_vertical_max = 0.895;             // [m/s]
  double w_pitch_yaw_max = 4.3, w_roll_max = 8.9;                    // [rad/s]
  double a_horizontal_max = 13.5, a_vertical_max = 9.2;              // [m/s^2]
  double wdot_pitch_yaw_max = 183.0, wdot_roll_max = 318.0;          // [rad/s^2]

  // z_NE per motor radian of q1 [m/rad], eq. (4).
  double MetresPerRadian() const { return lead_m_per_rev / (2 * M_PI); }
};

// ---------------------------------------------------------------------------------------------
// Forward kinematics.

// Handle pose X_NE from all seven joints.
Eigen::Isometry3d ForwardKinematics(const Vishard7Model& m, const Vector7d& q);

// Frames of joints 1..7 (index 0..6, origin on the joint axis, the joint's own rotation applied)
// and the handle E (index 7), all in N.
std::array<Eigen::Isometry3d, 8> JointFrames(const Vishard7Model& m, const Vector7d& q);

// Geometric Jacobian in N: rows 0-2 the velocity of E relative to N in N, rows 3-5 the angular
// velocity of E relative to N in N, columns q1..q7.
Matrix67d GeometricJacobian(const Vishard7Model& m, const Vector7d& q);

// Distance of E from the joint-2 axis for a given q3 [m].
double RadiusFromQ3(const Vishard7Model& m, double q3);

// yzx Euler angles (alpha, beta, gamma) of R = Ry(alpha) Rz(beta) Rx(gamma) (eq. 7). Never NaN:
// near cos(beta) = 0 alpha is taken from alpha_hint. alpha and gamma are unwrapped to the
// representative nearest to the hints. beta in [-pi/2, pi/2].
Eigen::Vector3d EulerYzxFromRotation(const Eigen::Matrix3d& R, double alpha_hint = 0,
                                     double gamma_hint = 0);
Eigen::Matrix3d RotationFromEulerYzx(const Eigen::Vector3d& euler);

// ---------------------------------------------------------------------------------------------
// Inverse function (Sec. 4.1.1).

// Flags of the inverse function (bit set).
enum IkFlag : uint32_t {
  kIkClamped = 1u << 0,       // the target was not admissible; the result is the clamped pose
  kIkSingular = 1u << 1,      // the target lay in a singular region (x = y = 0, stretched, cos b = 0)
  kIkJointLimit = 1u << 2,    // a joint limit bounded the result
  kIkWorkspace = 1u << 3,     // the Cartesian workspace (r_min, r_max, x_min) bounded the result
};

struct IkResult {
  Vector7d q = Vector7d::Zero();
  uint32_t flags = 0;
  Eigen::Vector3d p_NE_N = Eigen::Vector3d::Zero();      // position actually reached (clamped)
  Eigen::Matrix3d R_NE = Eigen::Matrix3d::Identity();    // orientation actually reached (clamped)
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();       // (alpha, beta, gamma) reached
  // Which bounds were active, per Cartesian coordinate, for projecting velocities:
  // -1 lower bound, +1 upper bound, 0 free. Order: z, r, phi (polar angle), alpha, beta, gamma.
  std::array<int8_t, 6> active{};
};

// Position-level inverse function: eq. (4), (5), (6), q4 = q4_0 - (q2 + q3), eq. (8)-(10).
// Targets outside the admissible set (joint limits, workspace, singular neighbourhoods) are
// clamped coordinate-wise in (z, r, phi, alpha, beta, gamma) to the nearest admissible value and
// flagged. q_hint (usually the previous solution) resolves the polar angle at x = y = 0, the
// Euler angles near cos(beta) = 0 and the 2 pi branch of q5 and q7; q5 and q7 are never wrapped
// to the other end of their range (they stop at the limit instead), so a continuous target gives
// a continuous q. Never NaN for finite input.
IkResult InverseKinematics(const Vishard7Model& m, const Eigen::Vector3d& p_NE_N,
                           const Eigen::Matrix3d& R_NE, const Vector7d& q_hint);

// The admissible set of the inverse function in the coordinates it clamps: z, the radius r around
// joint 2, the polar angle phi (which depends on r) and the Euler angles. *_joint tells whether a
// joint limit (true) or the Cartesian workspace (false) forms the bound.
struct AdmissibleBounds {
  double z_lo = 0, z_hi = 0;
  double r_lo = 0, r_hi = 0;
  bool r_lo_joint = false, r_hi_joint = false;
  double phi_lo = 0, phi_hi = 0;
  bool phi_lo_joint = false, phi_hi_joint = false;
  Eigen::Vector3d euler_lo = Eigen::Vector3d::Zero(), euler_hi = Eigen::Vector3d::Zero();
};
// Bounds at radius r (phi bounds depend on r; pass the clamped radius).
AdmissibleBounds ComputeAdmissibleBounds(const Vishard7Model& m, double r);

// Velocity-level inverse function at configuration q (a solution of the inverse function):
// qd1 from eq. (4), (qd2, qd3) = J^-1 (eq. 12) (xd, yd), qd4 = -(qd2 + qd3), the Euler rates from
// the body angular velocity by eq. (7) and qd5 = alpha_dot, qd6 = -beta_dot, qd7 = gamma_dot.
// v_NE_N: velocity of E relative to N in N; w_NE_E: angular velocity of E relative to N in E.
// Near singularities a damped inverse is used and *singular (if given) is set.
Vector7d InverseVelocity(const Vishard7Model& m, const Vector7d& q, const Eigen::Vector3d& v_NE_N,
                         const Eigen::Vector3d& w_NE_E, bool* singular = nullptr);

// The 3x3 matrix of eq. (7): Euler rates = EulerRateMatrix(beta, gamma) * w_E.
// Divides by cos(beta); callers keep |beta| away from pi/2 (the q6 limit does).
Eigen::Matrix3d EulerRateMatrix(double beta, double gamma);
// Its inverse: body angular velocity w_E = BodyRateMatrix(beta, gamma) * Euler rates (regular
// everywhere).
Eigen::Matrix3d BodyRateMatrix(double beta, double gamma);

// ---------------------------------------------------------------------------------------------
// Manipulability (Sec. 4.3.1).

// SCARA Jacobian d(x, y)/d(q2, q3), eq. (12).
Eigen::Matrix2d ScaraJacobian(const Vishard7Model& m, double q2, double q3);
// Speed-scaled Jacobian J R with R = diag(qd2_max, qd3_max), eq. (13)-(16).
Eigen::Matrix2d ScaledScaraJacobian(const Vishard7Model& m, double q2, double q3);
// Smallest singular value of a 2x2 matrix (closed form, stable).
double SmallestSingularValue(const Eigen::Matrix2d& A);
// Planar velocity manipulability sigma~_m: smallest singular value of eq. (16) [m/s]. Depends on
// q3 only.
double Manipulability(const Vishard7Model& m, double q3);

struct ManipulabilityOptimum {
  double q3 = 0;      // [rad]
  double r_opt = 0;   // radius of best manipulability around joint 2 [m] (Fig. 8)
  double sigma = 0;   // manipulability there [m/s]
};
// Maximises Manipulability over q3 within the q3 limits (grid search, then golden section).
ManipulabilityOptimum ComputeManipulabilityOptimum(const Vishard7Model& m);

// A comfortable operating configuration: E at (r_opt, 0, 0) in N, Euler angles zero.
Vector7d HomeConfiguration(const Vishard7Model& m);

// Joint references a drive takes (HAPTIC_<S>_COMMAND's q_ref, qd_ref): finite, positions within
// the joint limits (to 1e-9 of their range), speeds within speed_factor x qd_max.
bool ReferencesWithinLimits(const Vishard7Model& m, const double (&q_ref)[7], const double (&qd_ref)[7],
                            double speed_factor = 1.01);

}  // namespace tp
