#include "master/haptic_arm/walls.hpp"

#include <algorithm>
#include <cmath>

namespace tp {
namespace {

// Generalised wall force on a coordinate c (rate cd) with admissible interval [lo, hi], acting in
// the band of width `margin` at each end. Returns 0 outside the bands.
double Wall1D(double c, double cd, double lo, double hi, double margin, double k, double b) {
  double q = 0;
  const double d_hi = c - (hi - margin), d_lo = (lo + margin) - c;
  if (d_hi > 0) q += std::min(0.0, -k * d_hi - b * cd);
  if (d_lo > 0) q += std::max(0.0, k * d_lo - b * cd);
  return q;
}

}  // namespace

WallWrench ComputeWalls(const Vishard7Model& m, const WallConfig& w, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& v, const Eigen::Vector3d& euler,
                        const Eigen::Vector3d& w_E) {
  WallWrench out;
  const double r = std::hypot(p.x(), p.y());
  const AdmissibleBounds b = ComputeAdmissibleBounds(m, r);
  const double phi = r > 1e-9 ? std::atan2(p.y(), p.x()) : 0.5 * (b.phi_lo + b.phi_hi);
  const Eigen::Vector3d e_r(std::cos(phi), std::sin(phi), 0), e_phi(-std::sin(phi), std::cos(phi), 0);

  const double fz = Wall1D(p.z(), v.z(), b.z_lo, b.z_hi, w.margin_m, w.stiffness_N_m,
                           w.damping_Ns_m);
  const double fr = Wall1D(r, v.dot(e_r), b.r_lo, b.r_hi, w.margin_m, w.stiffness_N_m,
                           w.damping_Ns_m);
  // The polar wall in arc length r * phi, so margin and stiffness are in metres and N/m.
  const double rs = std::max(r, b.r_lo);
  const double fphi = Wall1D(rs * phi, v.dot(e_phi), rs * b.phi_lo, rs * b.phi_hi, w.margin_m,
                             w.stiffness_N_m, w.damping_Ns_m);
  out.f_N = fz * Eigen::Vector3d::UnitZ() + fr * e_r + fphi * e_phi;
  const bool r_joint = r > 0.5 * (b.r_lo + b.r_hi) ? b.r_hi_joint : b.r_lo_joint;
  const bool phi_joint = phi > 0.5 * (b.phi_lo + b.phi_hi) ? b.phi_hi_joint : b.phi_lo_joint;
  out.workspace = fz != 0 || (fr != 0 && !r_joint) || (fphi != 0 && !phi_joint);
  out.joint = (fr != 0 && r_joint) || (fphi != 0 && phi_joint);

  // Wrist limits on the Euler angles; the generalised torques map to a body torque by the
  // transpose of eq. (7) (power: tau . w = Q . euler_dot).
  const Eigen::Matrix3d E = EulerRateMatrix(euler[1], euler[2]);
  const Eigen::Vector3d rates = E * w_E;
  Eigen::Vector3d Q;
  for (int i = 0; i < 3; ++i) {
    Q[i] = Wall1D(euler[i], rates[i], b.euler_lo[i], b.euler_hi[i], w.margin_rad,
                  w.stiffness_Nm_rad, w.damping_Nms_rad);
  }
  out.tau_E = E.transpose() * Q;
  if (Q.cwiseAbs().maxCoeff() > 0) out.joint = true;
  return out;
}

}  // namespace tp
