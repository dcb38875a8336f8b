#include "common/kinematics/vishard7.hpp"

#include <algorithm>
#include <cmath>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Angle between link 2 and the line from joint 2 to E, for a tip radius r (law of cosines).
// For l2 = l3 = l this is acos(r / 2l), the second term of eq. (5).
double ElbowOffset(const Vishard7Model& m, double r) {
  return std::acos(Clamp((m.l2 * m.l2 + r * r - m.l3 * m.l3) / (2 * m.l2 * r), -1.0, 1.0));
}

// q3 for a tip radius r on the working elbow (q3 < 0). For l2 = l3 = l this is eq. (6) minus 2 pi.
double Q3FromRadius(const Vishard7Model& m, double r) {
  return -std::acos(Clamp((r * r - m.l2 * m.l2 - m.l3 * m.l3) / (2 * m.l2 * m.l3), -1.0, 1.0));
}

// Representative of `a` (mod 2 pi) nearest to `ref`.
double Unwrap(double a, double ref) { return ref + WrapAngle(a - ref); }

// Radial bounds of the admissible set: joint limits of q3 intersected with the workspace.
void RadialBounds(const Vishard7Model& m, double* r_lo, double* r_hi, bool* lo_is_joint,
                  bool* hi_is_joint) {
  const double rq_lo = RadiusFromQ3(m, m.q_min[2]);  // most folded
  const double rq_hi = RadiusFromQ3(m, m.q_max[2]);  // most stretched
  *lo_is_joint = rq_lo > m.r_min;
  *hi_is_joint = rq_hi < m.r_max;
  *r_lo = std::max(rq_lo, m.r_min);
  *r_hi = std::min(rq_hi, m.r_max);
}

// Admissible interval of the polar angle phi at radius r, from the half plane x >= x_min and the
// limits of q2 (q2 = phi + a) and q4 (q4 = q4_0 - (q2 + q3) = q4_0 - phi - a - q3).
// *lo_joint / *hi_joint tell whether a joint limit (rather than the workspace) is the bound.
void PolarBounds(const Vishard7Model& m, double r, double* lo, double* hi, bool* lo_joint,
                 bool* hi_joint) {
  const double a = ElbowOffset(m, r);
  const double b = a + Q3FromRadius(m, r);  // q2 + q3 = phi + b
  const double half = r > 1e-12 ? std::acos(Clamp(m.x_min / r, -1.0, 1.0)) : M_PI;
  *lo = -half;
  *hi = half;
  *lo_joint = *hi_joint = false;
  const double lo_q2 = m.q_min[1] - a, hi_q2 = m.q_max[1] - a;
  const double lo_q4 = m.q4_0 - m.q_max[3] - b, hi_q4 = m.q4_0 - m.q_min[3] - b;
  if (lo_q2 > *lo) { *lo = lo_q2; *lo_joint = true; }
  if (lo_q4 > *lo) { *lo = lo_q4; *lo_joint = true; }
  if (hi_q2 < *hi) { *hi = hi_q2; *hi_joint = true; }
  if (hi_q4 < *hi) { *hi = hi_q4; *hi_joint = true; }
}

// Clamps v into [lo, hi]; records the active side and returns true if it clamped.
bool ClampActive(double* v, double lo, double hi, int8_t* active) {
  if (*v < lo) { *v = lo; *active = -1; return true; }
  if (*v > hi) { *v = hi; *active = +1; return true; }
  *active = 0;
  return false;
}

}  // namespace

AdmissibleBounds ComputeAdmissibleBounds(const Vishard7Model& m, double r) {
  AdmissibleBounds b;
  const double k = m.MetresPerRadian();
  b.z_lo = k * m.q_min[0];
  b.z_hi = k * m.q_max[0];
  RadialBounds(m, &b.r_lo, &b.r_hi, &b.r_lo_joint, &b.r_hi_joint);
  PolarBounds(m, Clamp(r, b.r_lo, b.r_hi), &b.phi_lo, &b.phi_hi, &b.phi_lo_joint, &b.phi_hi_joint);
  b.euler_lo = Eigen::Vector3d(m.q_min[4], M_PI / 2 - m.q_max[5], m.q_min[6]);
  b.euler_hi = Eigen::Vector3d(m.q_max[4], M_PI / 2 - m.q_min[5], m.q_max[6]);
  return b;
}

double RadiusFromQ3(const Vishard7Model& m, double q3) {
  return std::sqrt(std::max(0.0, m.l2 * m.l2 + m.l3 * m.l3 + 2 * m.l2 * m.l3 * std::cos(q3)));
}

// ---------------------------------------------------------------------------------------------

std::array<Eigen::Isometry3d, 8> JointFrames(const Vishard7Model& m, const Vector7d& q) {
  std::array<Eigen::Isometry3d, 8> F;
  const double z = m.MetresPerRadian() * q[0];
  // Joint 1: carriage of the linear axis; the SCARA plane runs l4v above the handle point.
  F[0].setIdentity();
  F[0].translation() = Eigen::Vector3d(0, 0, z + m.l4v);
  // Joint 2 on the carriage, joint 3 at the end of link 2, joint 4 at the end of link 3 (vertical).
  F[1] = F[0];
  F[1].linear() = Rz(q[1]);
  F[2] = F[1];
  F[2].translation() += F[1].linear() * Eigen::Vector3d(m.l2, 0, 0);
  F[2].linear() = F[1].linear() * Rz(q[2]);
  F[3] = F[2];
  F[3].translation() += F[2].linear() * Eigen::Vector3d(m.l3, 0, 0);
  F[3].linear() = F[2].linear() * Rz(q[3]);
  // Wrist base (parallel to N when decoupled) and the intersection point E, l4v below joint 4.
  const Eigen::Matrix3d R_wrist = F[3].linear() * Rz(-m.q4_0);
  const Eigen::Vector3d p_E = F[3].translation() - Eigen::Vector3d(0, 0, m.l4v);
  // Joint 5: axis y of the wrist base, l4h beside E. Joint 6: axis -z of frame 5, l6 above E.
  // Joint 7: axis x of frame 6, l7 behind E. (l5 is the bracket between 5 and 6: shape only.)
  const Eigen::Matrix3d R5 = R_wrist * Ry(q[4]);
  const Eigen::Matrix3d R6 = R5 * Rz(M_PI / 2 - q[5]);
  const Eigen::Matrix3d R7 = R6 * Rx(q[6]);
  F[4].setIdentity();
  F[4].linear() = R5;
  F[4].translation() = p_E - R_wrist * Eigen::Vector3d(0, m.l4h, 0);
  F[5].setIdentity();
  F[5].linear() = R6;
  F[5].translation() = p_E + R5 * Eigen::Vector3d(0, 0, m.l6);
  F[6].setIdentity();
  F[6].linear() = R7;
  F[6].translation() = p_E - R6 * Eigen::Vector3d(m.l7, 0, 0);
  F[7].setIdentity();
  F[7].linear() = R7;
  F[7].translation() = p_E;
  return F;
}

Eigen::Isometry3d ForwardKinematics(const Vishard7Model& m, const Vector7d& q) {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c23 = std::cos(q[1] + q[2]), s23 = std::sin(q[1] + q[2]);
  Eigen::Isometry3d X;
  X.setIdentity();
  X.translation() = Eigen::Vector3d(m.l2 * c2 + m.l3 * c23, m.l2 * s2 + m.l3 * s23,
                                    m.MetresPerRadian() * q[0]);
  X.linear() = Rz(q[1] + q[2] + q[3] - m.q4_0) * Ry(q[4]) * Rz(M_PI / 2 - q[5]) * Rx(q[6]);
  return X;
}

Matrix67d GeometricJacobian(const Vishard7Model& m, const Vector7d& q) {
  Matrix67d J = Matrix67d::Zero();
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  J(2, 0) = m.MetresPerRadian();
  J(0, 1) = -m.l2 * s2 - m.l3 * s23;
  J(1, 1) = m.l2 * c2 + m.l3 * c23;
  J(0, 2) = -m.l3 * s23;
  J(1, 2) = m.l3 * c23;
  J(5, 1) = J(5, 2) = J(5, 3) = 1.0;
  const Eigen::Matrix3d R4 = Rz(q[1] + q[2] + q[3] - m.q4_0);
  const Eigen::Matrix3d R5 = R4 * Ry(q[4]);
  const Eigen::Matrix3d R6 = R5 * Rz(M_PI / 2 - q[5]);
  J.block<3, 1>(3, 4) = R4.col(1);
  J.block<3, 1>(3, 5) = -R5.col(2);
  J.block<3, 1>(3, 6) = R6.col(0);
  return J;
}

Eigen::Matrix3d RotationFromEulerYzx(const Eigen::Vector3d& e) {
  return Ry(e[0]) * Rz(e[1]) * Rx(e[2]);
}

Eigen::Vector3d EulerYzxFromRotation(const Eigen::Matrix3d& R, double alpha_hint,
                                     double gamma_hint) {
  // R = Ry(a) Rz(b) Rx(g): R(1,0) = sin b, R(0,0) = cos a cos b, R(2,0) = -sin a cos b.
  const double cb = std::hypot(R(0, 0), R(2, 0));
  const double alpha = cb > 1e-9 ? std::atan2(-R(2, 0), R(0, 0)) : alpha_hint;
  // With alpha known, Ry(-a) R = Rz(b) Rx(g) gives b and g robustly for any b.
  const Eigen::Matrix3d M = Ry(-alpha) * R;
  const double beta = std::atan2(M(1, 0), M(0, 0));
  const double gamma = std::atan2(M(2, 1), M(2, 2));
  return Eigen::Vector3d(Unwrap(alpha, alpha_hint), beta, Unwrap(gamma, gamma_hint));
}

Eigen::Matrix3d EulerRateMatrix(double beta, double gamma) {
  const double cb = std::cos(beta), sb = std::sin(beta);
  const double cg = std::cos(gamma), sg = std::sin(gamma);
  Eigen::Matrix3d E;  // eq. (7)
  E << 0, cg / cb, -sg / cb,
       0, sg, cg,
       1, -sb * cg / cb, sb * sg / cb;
  return E;
}

Eigen::Matrix3d BodyRateMatrix(double beta, double gamma) {
  const double cb = std::cos(beta), sb = std::sin(beta);
  const double cg = std::cos(gamma), sg = std::sin(gamma);
  Eigen::Matrix3d B;  // w_E = alpha_dot Rx(-g)Rz(-b) y + beta_dot Rx(-g) z + gamma_dot x
  B << sb, 0, 1,
       cg * cb, sg, 0,
       -sg * cb, cg, 0;
  return B;
}

namespace {

// Stage 1 of the inverse function: a finite target. Not reachable for validated inputs; never
// propagate NaN: the pose of the hint (or of home), clamped to the limits, flagged.
void MakeTargetFinite(const Vishard7Model& m, const Vector7d& q_hint, Eigen::Vector3d* p,
                      Eigen::Matrix3d* R, IkResult* out) {
  if (p->allFinite() && R->allFinite() && q_hint.allFinite()) return;
  Vector7d q = q_hint.allFinite() ? q_hint : HomeConfiguration(m);
  q = q.cwiseMax(m.q_min).cwiseMin(m.q_max);
  const Eigen::Isometry3d X = ForwardKinematics(m, q);
  *p = X.translation();
  *R = X.linear();
  out->flags |= kIkClamped | kIkSingular;
}

// The position reached, in the coordinates the inverse function clamps, and the admissible set
// at its radius (which also bounds the wrist).
struct IkPosition {
  double z = 0, r = 0, phi = 0;
  AdmissibleBounds bounds;
};

// Stage 2: the linear axis, eq. (4), and the SCARA in polar coordinates (r, phi) around joint 2,
// each clamped to the admissible set; sets q1..q4 (eq. (5), (6), decoupling) and the flags.
IkPosition SolvePosition(const Vishard7Model& m, const Eigen::Vector3d& p,
                         const Eigen::Vector3d& p_hint, IkResult* out) {
  IkPosition x;
  const double k = m.MetresPerRadian();
  x.z = p.z();
  x.r = std::hypot(p.x(), p.y());
  const AdmissibleBounds b0 = ComputeAdmissibleBounds(m, x.r);
  if (ClampActive(&x.z, b0.z_lo, b0.z_hi, &out->active[0])) out->flags |= kIkClamped | kIkJointLimit;

  if (x.r > 1e-9) {
    x.phi = std::atan2(p.y(), p.x());
  } else {  // x = y = 0: the direction is undefined; keep the hint's
    x.phi = std::atan2(p_hint.y(), p_hint.x());
  }
  if (x.r < RadiusFromQ3(m, m.q_min[2]) || x.r > RadiusFromQ3(m, m.q_max[2])) out->flags |= kIkSingular;
  if (ClampActive(&x.r, b0.r_lo, b0.r_hi, &out->active[1])) {
    const bool joint = out->active[1] < 0 ? b0.r_lo_joint : b0.r_hi_joint;
    out->flags |= kIkClamped | (joint ? kIkJointLimit : kIkWorkspace);
  }
  x.bounds = ComputeAdmissibleBounds(m, x.r);
  const AdmissibleBounds& b = x.bounds;
  x.phi = Unwrap(x.phi, 0.5 * (b.phi_lo + b.phi_hi));
  if (ClampActive(&x.phi, b.phi_lo, b.phi_hi, &out->active[2])) {
    const bool joint = out->active[2] < 0 ? b.phi_lo_joint : b.phi_hi_joint;
    out->flags |= kIkClamped | (joint ? kIkJointLimit : kIkWorkspace);
  }
  const double a = ElbowOffset(m, x.r);
  out->q[0] = x.z / k;
  out->q[1] = x.phi + a;                 // eq. (5)
  out->q[2] = Q3FromRadius(m, x.r);      // eq. (6), modulo 2 pi
  out->q[3] = m.q4_0 - (out->q[1] + out->q[2]);  // decoupling
  return x;
}

// Stage 3: the wrist, eq. (8)-(10): q5 = alpha, q6 = pi/2 - beta, q7 = gamma, clamped to the
// bounds b; returns the Euler angles reached.
Eigen::Vector3d SolveWrist(const AdmissibleBounds& b, const Eigen::Matrix3d& R,
                           const Vector7d& q_hint, IkResult* out) {
  Eigen::Vector3d e = EulerYzxFromRotation(R, q_hint[4], q_hint[6]);
  if (e[1] < b.euler_lo[1] || e[1] > b.euler_hi[1]) {
    // Not reachable in orientation. Every rotation has a second yzx branch
    // (alpha + pi, pi - beta, gamma + pi) with |beta| >= pi/2; past the wrist singularity the
    // principal branch flips alpha and gamma by pi. Clamp on the branch that continues the hint.
    const Eigen::Vector3d other(Unwrap(e[0] + M_PI, q_hint[4]),
                                e[1] >= 0 ? M_PI - e[1] : -M_PI - e[1],
                                Unwrap(e[2] + M_PI, q_hint[6]));
    auto distance = [&](const Eigen::Vector3d& c) {
      return std::abs(c[0] - q_hint[4]) + std::abs(c[2] - q_hint[6]);
    };
    if (distance(other) < distance(e)) e = other;
  }
  for (int i = 0; i < 3; ++i) {
    if (ClampActive(&e[i], b.euler_lo[i], b.euler_hi[i], &out->active[3 + i])) {
      out->flags |= kIkClamped | kIkJointLimit | (i == 1 ? kIkSingular : 0u);
    }
  }
  out->q[4] = e[0];
  out->q[5] = M_PI / 2 - e[1];
  out->q[6] = e[2];
  return e;
}

}  // namespace

IkResult InverseKinematics(const Vishard7Model& m, const Eigen::Vector3d& p_target,
                           const Eigen::Matrix3d& R_target, const Vector7d& q_hint) {
  IkResult out;
  Eigen::Vector3d p = p_target;
  Eigen::Matrix3d R = R_target;
  MakeTargetFinite(m, q_hint, &p, &R, &out);
  const Eigen::Isometry3d X_hint = ForwardKinematics(m, q_hint.allFinite() ? q_hint : Vector7d::Zero());
  const IkPosition x = SolvePosition(m, p, X_hint.translation(), &out);
  const Eigen::Vector3d e = SolveWrist(x.bounds, R, q_hint, &out);
  // Numerical safety net (the construction keeps q inside the limits already).
  out.q = out.q.cwiseMax(m.q_min).cwiseMin(m.q_max);

  out.euler = e;
  out.p_NE_N = Eigen::Vector3d(x.r * std::cos(x.phi), x.r * std::sin(x.phi), x.z);
  out.R_NE = RotationFromEulerYzx(e);
  return out;
}

Vector7d InverseVelocity(const Vishard7Model& m, const Vector7d& q, const Eigen::Vector3d& v,
                         const Eigen::Vector3d& w_E, bool* singular) {
  Vector7d qd = Vector7d::Zero();
  bool sing = false;
  qd[0] = v.z() / m.MetresPerRadian();  // eq. (4)
  const Eigen::Matrix2d J = ScaraJacobian(m, q[1], q[2]);
  const double det = J.determinant();  // l2 l3 sin q3
  const double det_min = 1e-3 * m.l2 * m.l3;
  Eigen::Vector2d qd23;
  if (std::abs(det) > det_min) {
    Eigen::Matrix2d Jinv;
    Jinv << J(1, 1), -J(0, 1), -J(1, 0), J(0, 0);
    qd23 = Jinv * v.head<2>() / det;
  } else {  // damped least squares near the stretched/folded singularity
    const double lambda2 = det_min;
    qd23 = J.transpose() * (J * J.transpose() + lambda2 * Eigen::Matrix2d::Identity()).inverse() *
           v.head<2>();
    sing = true;
  }
  qd[1] = qd23[0];
  qd[2] = qd23[1];
  qd[3] = -(qd23[0] + qd23[1]);
  double beta = M_PI / 2 - q[5];
  const double cb_min = 1e-3;
  if (std::cos(beta) < cb_min) {
    beta = std::copysign(std::acos(cb_min), beta);
    sing = true;
  }
  const Eigen::Vector3d rates = EulerRateMatrix(beta, q[6]) * w_E;  // eq. (7)
  qd[4] = rates[0];
  qd[5] = -rates[1];
  qd[6] = rates[2];
  if (singular) *singular = sing;
  return qd;
}

// ---------------------------------------------------------------------------------------------

Eigen::Matrix2d ScaraJacobian(const Vishard7Model& m, double q2, double q3) {
  const double s2 = std::sin(q2), c2 = std::cos(q2);
  const double s23 = std::sin(q2 + q3), c23 = std::cos(q2 + q3);
  Eigen::Matrix2d J;  // eq. (12)
  J << -m.l2 * s2 - m.l3 * s23, -m.l3 * s23,
        m.l2 * c2 + m.l3 * c23,  m.l3 * c23;
  return J;
}

Eigen::Matrix2d ScaledScaraJacobian(const Vishard7Model& m, double q2, double q3) {
  // eq. (16): J R, R = diag(qd2_max, qd3_max) (eq. 13)
  return ScaraJacobian(m, q2, q3) * Eigen::Vector2d(m.qd_max[1], m.qd_max[2]).asDiagonal();
}

double SmallestSingularValue(const Eigen::Matrix2d& A) {
  const double a = A(0, 0), b = A(0, 1), c = A(1, 0), d = A(1, 1);
  const double s1 = std::hypot(a + d, c - b), s2 = std::hypot(a - d, c + b);
  const double sigma_max = 0.5 * (s1 + s2);
  if (sigma_max <= 0) return 0.0;
  return std::abs(a * d - b * c) / sigma_max;
}

double Manipulability(const Vishard7Model& m, double q3) {
  return SmallestSingularValue(ScaledScaraJacobian(m, 0.0, q3));
}

ManipulabilityOptimum ComputeManipulabilityOptimum(const Vishard7Model& m) {
  const double lo = m.q_min[2], hi = m.q_max[2];
  constexpr int kGrid = 720;
  int best = 0;
  double best_s = -1;
  for (int i = 0; i <= kGrid; ++i) {
    const double s = Manipulability(m, lo + (hi - lo) * i / kGrid);
    if (s > best_s) {
      best_s = s;
      best = i;
    }
  }
  double a = lo + (hi - lo) * std::max(0, best - 1) / kGrid;
  double b = lo + (hi - lo) * std::min(kGrid, best + 1) / kGrid;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = Manipulability(m, x1), f2 = Manipulability(m, x2);
  while (b - a > 1e-12) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = Manipulability(m, x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = Manipulability(m, x1);
    }
  }
  ManipulabilityOptimum o;
  o.q3 = 0.5 * (a + b);
  o.sigma = Manipulability(m, o.q3);
  o.r_opt = RadiusFromQ3(m, o.q3);
  return o;
}

Vector7d HomeConfiguration(const Vishard7Model& m) {
  const ManipulabilityOptimum o = ComputeManipulabilityOptimum(m);
  return InverseKinematics(m, Eigen::Vector3d(o.r_opt, 0, 0), Eigen::Matrix3d::Identity(),
                           Vector7d::Zero())
      .q;
}

bool ReferencesWithinLimits(const Vishard7Model& m, const double (&q_ref)[7], const double (&qd_ref)[7],
                            double speed_factor) {
  for (int i = 0; i < 7; ++i) {
    const double tol = 1e-9 * (1 + std::abs(m.q_max[i] - m.q_min[i]));
    if (!std::isfinite(q_ref[i]) || !std::isfinite(qd_ref[i]) || q_ref[i] < m.q_min[i] - tol ||
        q_ref[i] > m.q_max[i] + tol || std::abs(qd_ref[i]) > speed_factor * m.qd_max[i]) {
      return false;
    }
  }
  return true;
}

}  // namespace tp
