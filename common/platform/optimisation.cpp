#include "common/platform/optimisation.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>

#include "common/geometry/geometry.hpp"
#include "tp/platform_target_t.hpp"

namespace tp {
namespace {

// Unit normal of the base line pointing from the platform towards the hands.
Eigen::Vector2d BaseNormal(const ArmMounting& m) {
  const Eigen::Vector2d y = (m.p_PNr - m.p_PNl).normalized();
  return {y.y(), -y.x()};
}

}  // namespace

double ArmMounting::n_P() const { return (0.5 * (p_PNl + p_PNr)).dot(BaseNormal(*this)); }

ArmMounting SymmetricMounting(double d_P, double n_P) {
  ArmMounting m;
  m.p_PNl = Eigen::Vector2d(n_P, -0.5 * d_P);
  m.p_PNr = Eigen::Vector2d(n_P, 0.5 * d_P);
  return m;
}

OptimalPose OptimalRelativePose(const Eigen::Vector2d& p_PL, const Eigen::Vector2d& p_PR,
                                const ArmMounting& mounting, double r_opt,
                                const OptimisationConfig& config) {
  OptimalPose out;
  // Base frame Nb: origin at the base midpoint, x along the base normal; its pose in P.
  const Eigen::Vector2d x_Nb = BaseNormal(mounting);
  const Eigen::Vector2d p_PNb = 0.5 * (mounting.p_PNl + mounting.p_PNr);
  const double theta_Nb = std::atan2(x_Nb.y(), x_Nb.x());
  const double d_P = mounting.d_P();

  const Eigen::Vector2d d = p_PR - p_PL;          // eq. (17)
  const Eigen::Vector2d x_M = 0.5 * (p_PR + p_PL);  // eq. (18)
  const double dist = d.norm();
  Eigen::Vector2d n;
  double signed_dist = dist;
  if (dist < config.coincident_distance) {
    n = x_Nb;
    out.flags |= platform_target_t::FLAG_HANDLES_COINCIDENT;
  } else {
    n = Eigen::Vector2d(d.y(), -d.x()) / dist;  // eq. (19): d/|d| x e_z
    if (n.dot(x_Nb) < 0) {                       // crossed handles
      n = -n;
      signed_dist = -dist;
    }
  }
  if (signed_dist < d_P) out.flags |= platform_target_t::FLAG_HANDLES_TOO_CLOSE;

  const double lateral = 0.5 * (signed_dist - d_P);  // handle offset from its base along the line
  double radicand = r_opt * r_opt - lateral * lateral;
  if (radicand < 0) {
    radicand = 0;
    out.flags |= platform_target_t::FLAG_SQRT_CLAMPED;
  }
  const double n_base = std::sqrt(radicand);  // eq. (20) without n_P
  if (std::hypot(n_base, lateral) > config.reach_radius) {
    out.flags |= platform_target_t::FLAG_HANDLES_TOO_FAR;
  }
  out.n_opt = n_base + p_PNb.dot(x_Nb);  // eq. (20)

  // Optimal base frame: origin x_M - n_base n, heading of n (eq. 21, 22); the platform follows
  // from the fixed mounting offset X_PNb.
  const double psi_Nb = std::atan2(n.y(), n.x());
  const double psi = WrapAngle(psi_Nb - theta_Nb);
  const Eigen::Vector2d p = x_M - n_base * n - Eigen::Rotation2Dd(psi) * p_PNb;
  out.x = p.x();
  out.y = p.y();
  out.psi = psi;
  return out;
}

Eigen::Vector3d OptimalPoseRate(const Eigen::Vector2d& p_PL, const Eigen::Vector2d& p_PR,
                                const Eigen::Vector2d& v_PL, const Eigen::Vector2d& v_PR,
                                const ArmMounting& mounting, double r_opt,
                                const OptimisationConfig& config, double h) {
  const OptimalPose a = OptimalRelativePose(p_PL - h * v_PL, p_PR - h * v_PR, mounting, r_opt, config);
  const OptimalPose b = OptimalRelativePose(p_PL + h * v_PL, p_PR + h * v_PR, mounting, r_opt, config);
  return Eigen::Vector3d(b.x - a.x, b.y - a.y, WrapAngle(b.psi - a.psi)) / (2 * h);
}

Eigen::Vector2d EffectiveHandle(const Eigen::Vector2d& p_PE, const Eigen::Vector2d& p_PS,
                                double forward, const ArmWorkspaceConfig& c, bool* moved) {
  const Eigen::Vector2d rel = p_PE - p_PS;
  const double rho = rel.norm();
  const double theta = rho > 1e-9 ? WrapAngle(std::atan2(rel.y(), rel.x()) - forward) : 0.0;
  const double rho_eff = std::clamp(rho, c.inner_radius_min, c.inner_radius_max);
  const double theta_eff = std::clamp(theta, -c.inner_half_angle, c.inner_half_angle);
  const bool changed = rho_eff != rho || theta_eff != theta;
  if (moved) *moved = changed;
  if (!changed) return p_PE;
  const double a = forward + theta_eff;
  return p_PS + rho_eff * Eigen::Vector2d(std::cos(a), std::sin(a));
}

}  // namespace tp
