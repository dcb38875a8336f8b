#include "teleoperator/remote_model/arm_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace tp::remote {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d Rx(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// Clamps q[i] to its limits; returns true if it had to.
bool ClampJoint(const ArmKinematics& k, int i, double* q) {
  const double c = std::clamp(*q, k.q_min[i], k.q_max[i]);
  const bool clamped = c != *q;
  *q = c;
  return clamped;
}

// True if a and b are the same angle modulo 2 pi (to 1e-9 rad).
bool SameAngle(double a, double b) {
  const double d = std::remainder(a - b, 2.0 * M_PI);
  return std::abs(d) < 1e-9;
}

}  // namespace

double NearestBranch(double a, double near, double lo, double hi) {
  const double two_pi = 2.0 * M_PI;
  const double base = a + two_pi * std::round((near - a) / two_pi);
  double best = NAN;
  for (double cand : {base, base - two_pi, base + two_pi}) {
    if (cand < lo || cand > hi) continue;
    if (std::isnan(best) || std::abs(cand - near) < std::abs(best - near)) best = cand;
  }
  if (!std::isnan(best)) return best;
  // No representative inside the range: stop at the bound nearer to the target angle.
  return std::abs(std::remainder(lo - a, two_pi)) < std::abs(std::remainder(hi - a, two_pi)) ? lo
                                                                                             : hi;
}

Vector3d EulerYzx(const Matrix3d& R, double a_hint) {
  // R = Ry(a) Rz(b) Rx(c): R(1,0) = sin b, R(0,0) = cos a cos b, R(2,0) = -sin a cos b.
  const double b = std::asin(std::clamp(R(1, 0), -1.0, 1.0));
  const double cb = std::hypot(R(0, 0), R(2, 0));
  const double a = cb > 1e-9 ? std::atan2(-R(2, 0), R(0, 0)) : a_hint;
  // With a known: Ry(a)^T R = Rz(b) Rx(c), whose row 2 is (0, sin c, cos c).
  const Matrix3d M = Ry(a).transpose() * R;
  const double c = std::atan2(M(2, 1), M(2, 2));
  return Vector3d(a, b, c);
}

Eigen::Isometry3d ArmForwardKinematics(const ArmKinematics& k, const ArmVector& q) {
  const double q23 = q[1] + q[2];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Vector3d(k.l2 * std::cos(q[1]) + k.l3 * std::cos(q23),
                             k.l2 * std::sin(q[1]) + k.l3 * std::sin(q23), q[0]);
  X.linear() = Rz(q23 + q[3]) * Ry(q[4]) * Rz(q[5]) * Rx(q[6]);
  return X;
}

ArmJacobian ArmGeometricJacobian(const ArmKinematics& k, const ArmVector& q) {
  ArmJacobian J = ArmJacobian::Zero();
  const double q23 = q[1] + q[2];
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const double s23 = std::sin(q23), c23 = std::cos(q23);
  J(2, 0) = 1.0;
  J(0, 1) = -k.l2 * s2 - k.l3 * s23;
  J(1, 1) = k.l2 * c2 + k.l3 * c23;
  J(0, 2) = -k.l3 * s23;
  J(1, 2) = k.l3 * c23;
  J.block<3, 1>(3, 1) = Vector3d::UnitZ();
  J.block<3, 1>(3, 2) = Vector3d::UnitZ();
  J.block<3, 1>(3, 3) = Vector3d::UnitZ();
  const Matrix3d R4 = Rz(q23 + q[3]);
  const Matrix3d R5 = R4 * Ry(q[4]);
  const Matrix3d R6 = R5 * Rz(q[5]);
  J.block<3, 1>(3, 4) = R4 * Vector3d::UnitY();
  J.block<3, 1>(3, 5) = R5 * Vector3d::UnitZ();
  J.block<3, 1>(3, 6) = R6 * Vector3d::UnitX();
  return J;
}

ArmIkResult ArmInverseKinematics(const ArmKinematics& k, const Eigen::Isometry3d& X_AH,
                                 const ArmVector& q_near) {
  ArmIkResult out;
  if (!X_AH.matrix().allFinite() || !q_near.allFinite()) {
    out.q = q_near.allFinite() ? q_near : ArmVector::Zero();
    out.flags = kArmIkBadInput;
    return out;
  }
  ArmVector& q = out.q;
  const Vector3d p = X_AH.translation();

  // Linear axis, eq. (4) with q1 in metres.
  q[0] = p.z();
  if (ClampJoint(k, 0, &q[0])) out.flags |= kArmIkJointClamped;

  // SCARA, eq. (5)-(6) generalised to l2 != l3 and either elbow side.
  double x = p.x(), y = p.y();
  double r = std::hypot(x, y);
  if (r < k.reach_min || r > k.reach_max) {
    out.flags |= kArmIkReachClamped;
    double phi = std::atan2(y, x);
    if (r < 1e-9) {  // on the singular axis: keep the direction the arm points in now
      const Vector3d p_near = ArmForwardKinematics(k, q_near).translation();
      phi = std::atan2(p_near.y(), p_near.x());
    }
    r = std::clamp(r, k.reach_min, k.reach_max);
    x = r * std::cos(phi);
    y = r * std::sin(phi);
  }
  const double c3 =
      std::clamp((r * r - k.l2 * k.l2 - k.l3 * k.l3) / (2.0 * k.l2 * k.l3), -1.0, 1.0);
  q[2] = (k.elbow >= 0 ? 1.0 : -1.0) * std::acos(c3);
  q[1] = std::atan2(y, x) - std::atan2(k.l3 * std::sin(q[2]), k.l2 + k.l3 * std::cos(q[2]));
  q[1] = NearestBranch(q[1], q_near[1], k.q_min[1], k.q_max[1]);
  if (ClampJoint(k, 1, &q[1])) out.flags |= kArmIkJointClamped;
  if (ClampJoint(k, 2, &q[2])) out.flags |= kArmIkJointClamped;

  // Decoupling q4 = q4_0 - (q2 + q3) (Sec. 4.1.1).
  const double q4 = k.q4_0 - (q[1] + q[2]);
  q[3] = NearestBranch(q4, q_near[3], k.q_min[3], k.q_max[3]);
  if (!SameAngle(q[3], q4)) out.flags |= kArmIkJointClamped;

  // Wrist from yzx Euler angles of the hand relative to the decoupled wrist base (eq. 8-10).
  const double yaw = q[1] + q[2] + q[3];
  const Vector3d e = EulerYzx(Rz(yaw).transpose() * X_AH.linear(), q_near[4]);
  q[4] = NearestBranch(e[0], q_near[4], k.q_min[4], k.q_max[4]);
  if (!SameAngle(q[4], e[0])) out.flags |= kArmIkJointClamped;
  q[5] = e[1];
  if (std::abs(q[5]) > k.wrist_beta_max) {
    out.flags |= kArmIkWristSingular;
    q[5] = std::clamp(q[5], -k.wrist_beta_max, k.wrist_beta_max);
  }
  if (ClampJoint(k, 5, &q[5])) out.flags |= kArmIkJointClamped;
  q[6] = NearestBranch(e[2], q_near[6], k.q_min[6], k.q_max[6]);
  if (!SameAngle(q[6], e[2])) out.flags |= kArmIkJointClamped;
  return out;
}

ArmVector ArmJointVelocities(const ArmKinematics& k, const ArmVector& q, const Vector3d& v,
                             const Vector3d& w, bool* singular) {
  ArmVector qd = ArmVector::Zero();
  bool sing = false;
  if (!q.allFinite() || !v.allFinite() || !w.allFinite()) {
    if (singular) *singular = true;
    return qd;
  }
  qd[0] = v.z();

  // SCARA: (qd2, qd3) = J^-1 (xd, yd), J of eq. (12); damped near det J = l2 l3 sin q3 = 0.
  const double q23 = q[1] + q[2];
  Eigen::Matrix2d J;
  J << -k.l2 * std::sin(q[1]) - k.l3 * std::sin(q23), -k.l3 * std::sin(q23),
      k.l2 * std::cos(q[1]) + k.l3 * std::cos(q23), k.l3 * std::cos(q23);
  const double det = J.determinant();
  const double det_min = 0.05 * k.l2 * k.l3;  // |sin q3| < 0.05
  Eigen::Vector2d qd23;
  if (std::abs(det) >= det_min) {
    qd23 = J.inverse() * v.head<2>();
  } else {
    sing = true;
    const Eigen::Matrix2d JJt = J * J.transpose() + det_min * Eigen::Matrix2d::Identity();
    qd23 = J.transpose() * JJt.inverse() * v.head<2>();
  }
  qd[1] = qd23[0];
  qd[2] = qd23[1];
  qd[3] = -(qd[1] + qd[2]);

  // Wrist: w' = Rz(yaw)^T w = [e_y, Ry(a) e_z, Ry(a) Rz(b) e_x] (ad, bd, cd).
  const double a = q[4], b = q[5];
  Eigen::Matrix3d E;
  E.col(0) = Vector3d::UnitY();
  E.col(1) = Vector3d(std::sin(a), 0.0, std::cos(a));
  E.col(2) = Vector3d(std::cos(a) * std::cos(b), std::sin(b), -std::sin(a) * std::cos(b));
  const Vector3d w_local = Rz(q23 + q[3]).transpose() * w;
  if (std::abs(std::cos(b)) >= 1e-3) {
    qd.tail<3>() = E.inverse() * w_local;
  } else {
    sing = true;
    const Eigen::Matrix3d EEt = E * E.transpose() + 1e-3 * Eigen::Matrix3d::Identity();
    qd.tail<3>() = E.transpose() * EEt.inverse() * w_local;
  }
  if (singular) *singular = sing;
  return qd;
}

}  // namespace tp::remote
