#include "master/haptic_arm/admittance.hpp"

#include <algorithm>
#include <cmath>

namespace tp {
namespace {

// Largest factor s <= 1 with |s x_i| <= limit_i for every axis.
double AxisScale(const Eigen::Vector3d& x, const Eigen::Vector3d& limit) {
  double s = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(x[i]) > limit[i]) s = std::min(s, limit[i] / std::abs(x[i]));
  }
  return s;
}

// Largest factor s <= 1 with |s x_xy| <= h and |s x_z| <= v.
double HorizontalVerticalScale(const Eigen::Vector3d& x, double h, double v) {
  double s = 1.0;
  const double n_h = x.head<2>().norm();
  if (n_h > h) s = h / n_h;
  if (std::abs(x.z()) > v) s = std::min(s, v / std::abs(x.z()));
  return s;
}

}  // namespace

double MassDamperStep(double m, double d, double f, double dt, double* v) {
  const double v0 = *v;
  if (d <= 1e-12 * m) {  // eq. (1): pure double integrator
    *v = v0 + f / m * dt;
    return v0 * dt + 0.5 * f / m * dt * dt;
  }
  const double tau = m / d, x = dt / tau;
  const double one_minus_e = -std::expm1(-x);        // 1 - exp(-dt/tau)
  const double v_inf = f / d;
  *v = v_inf + (v0 - v_inf) * (1.0 - one_minus_e);
  // dt - tau (1 - e), written without cancellation for small x.
  const double ramp = tau * (x - one_minus_e);
  return tau * one_minus_e * v0 + v_inf * ramp;
}

Admittance::Admittance(const AdmittanceConfig& config, const Vishard7Model& model)
    : config_(config),
      w_max_E_(model.w_roll_max, model.w_pitch_yaw_max, model.w_pitch_yaw_max),
      wdot_max_E_(model.wdot_roll_max, model.wdot_pitch_yaw_max, model.wdot_pitch_yaw_max),
      v_h_max_(model.v_horizontal_max),
      v_v_max_(model.v_vertical_max),
      a_h_max_(model.a_horizontal_max),
      a_v_max_(model.a_vertical_max) {}

void Admittance::Reset(const Eigen::Vector3d& p_WE_W, const Eigen::Matrix3d& R_WE) {
  p_W_ = p_WE_W;
  R_WE_ = R_WE;
  v_W_.setZero();
  w_E_.setZero();
}

void Admittance::SetPose(const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_WE) {
  p_W_ = p_W;
  R_WE_ = R_WE;
}

void Admittance::SetVelocity(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_E) {
  v_W_ = v_W;
  w_E_ = w_E;
}

uint32_t Admittance::Step(double dt, const Eigen::Vector3d& f_W, const Eigen::Vector3d& tau_E) {
  if (!(dt > 0)) return 0;
  const uint32_t flags = StepTranslation(dt, f_W);
  return flags | StepRotation(dt, tau_E);
}

uint32_t Admittance::StepTranslation(double dt, const Eigen::Vector3d& f_W) {
  uint32_t flags = 0;
  const AdmittanceConfig& c = config_;
  // Translation, eq. (1) with damping, exact per axis of W.
  const Eigen::Vector3d m(c.mass_horizontal_kg, c.mass_horizontal_kg, c.mass_vertical_kg);
  const Eigen::Vector3d d(c.damping_horizontal_Ns_m, c.damping_horizontal_Ns_m,
                          c.damping_vertical_Ns_m);
  const Eigen::Vector3d v0 = v_W_;
  Eigen::Vector3d v1 = v0, dx;
  for (int i = 0; i < 3; ++i) dx[i] = MassDamperStep(m[i], d[i], f_W[i], dt, &v1[i]);
  // Acceleration and velocity limits (direction kept); the limited step integrates trapezoidally.
  const Eigen::Vector3d dv = v1 - v0;
  const double sa = HorizontalVerticalScale(dv, a_h_max_ * dt, a_v_max_ * dt);
  if (sa < 1.0) {
    v1 = v0 + sa * dv;
    flags |= kAdmAccelerationLimit;
  }
  const double sv = HorizontalVerticalScale(v1, v_h_max_, v_v_max_);
  if (sv < 1.0) {
    v1 *= sv;
    flags |= kAdmVelocityLimit;
  }
  if (sa < 1.0 || sv < 1.0) dx = 0.5 * (v0 + v1) * dt;
  p_W_ += dx;
  v_W_ = v1;
  return flags;
}

uint32_t Admittance::StepRotation(double dt, const Eigen::Vector3d& tau_E) {
  uint32_t flags = 0;
  const AdmittanceConfig& c = config_;
  // Rotation: Euler's equations in the principal axes of E. The gyroscopic term is frozen over
  // the step; the linear part is exact per axis.
  const Eigen::Vector3d& I = c.inertia_kgm2;
  const Eigen::Vector3d w0 = w_E_;
  const Eigen::Vector3d tau = tau_E - w0.cross(I.cwiseProduct(w0));
  Eigen::Vector3d w1 = w0, dth;
  for (int i = 0; i < 3; ++i) {
    dth[i] = MassDamperStep(I[i], c.damping_rot_Nms_rad[i], tau[i], dt, &w1[i]);
  }
  const Eigen::Vector3d dw = w1 - w0;
  const double sr = AxisScale(dw, wdot_max_E_ * dt);
  if (sr < 1.0) {
    w1 = w0 + sr * dw;
    flags |= kAdmAccelerationLimit;
  }
  const double sw = AxisScale(w1, w_max_E_);
  if (sw < 1.0) {
    w1 *= sw;
    flags |= kAdmVelocityLimit;
  }
  if (sr < 1.0 || sw < 1.0) dth = 0.5 * (w0 + w1) * dt;
  const double angle = dth.norm();
  if (angle > 1e-15) {
    R_WE_ = R_WE_ * Eigen::AngleAxisd(angle, dth / angle).toRotationMatrix();
  }
  // Keep R orthonormal over hours of integration.
  R_WE_ = Eigen::Quaterniond(R_WE_).normalized().toRotationMatrix();
  w_E_ = w1;
  return flags;
}

}  // namespace tp
