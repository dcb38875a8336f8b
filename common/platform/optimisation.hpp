#pragma once
// Position optimisation of the mobile platform (section 4.3): the optimal platform pose relative
// to the current platform frame P from the two handle positions (eq. 17-22), and the effective
// handle positions from the human arm workspace (section 4.3.3, Fig. 10). Planar, in P.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace tp {

// Where the two haptic arm bases N_L, N_R sit on the platform (positions in P [m]). The paper's
// symmetric mounting is p_PNl = (n_P, -d_P/2), p_PNr = (n_P, +d_P/2); any mounting works here.
struct ArmMounting {
  Eigen::Vector2d p_PNl{0.25, -0.3};
  Eigen::Vector2d p_PNr{0.25, 0.3};
  double d_P() const { return (p_PNr - p_PNl).norm(); }
  // Offset of the base midpoint along the base normal (the paper's n_P).
  double n_P() const;
};
ArmMounting SymmetricMounting(double d_P, double n_P);

struct OptimisationConfig {
  double coincident_distance = 0.02;  // [m] handles closer than this: no line direction
  double reach_radius = 0.68;         // [m] farthest horizontal handle distance from its base
};

// Result: the optimal pose of P relative to the current P (X_P,Popt), and diagnostics.
struct OptimalPose {
  double x = 0, y = 0, psi = 0;  // [m, m, rad], psi in [-pi/2, pi/2]
  double n_opt = 0;              // eq. (20): platform centre to handle midpoint along n [m]
  int32_t flags = 0;             // platform_target_t::FLAG_HANDLES_* / FLAG_SQRT_CLAMPED
};

// Optimal relative pose from handle positions p_PL, p_PR in P (eq. 17-22): the arm bases' line
// parallel to the handle line, the base midpoint on its perpendicular bisector, and both handles
// at distance r_opt from their bases (mirror-symmetric arm configurations). Cases eq. (20) leaves
// open, each with a defined result:
//  - coincident handles (|d| < coincident_distance): the line has no direction; the current
//    heading is kept (n = base normal), FLAG_HANDLES_COINCIDENT | FLAG_HANDLES_TOO_CLOSE;
//  - crossed handles (the normal of eq. 19 points away from the platform's forward side): n is
//    reversed so the platform keeps facing the operator, and the signed handle distance is
//    negative; signed distance < d_P gives FLAG_HANDLES_TOO_CLOSE (the formula still holds);
//  - negative radicand in eq. (20): clamped to 0 (handles on the base line, as near to the r_opt
//    circle as the symmetric configuration allows), FLAG_SQRT_CLAMPED;
//  - a handle farther than reach_radius from its base in that pose: FLAG_HANDLES_TOO_FAR (the
//    result is the clamped pose).
// r_opt > 0. Never allocates or throws.
OptimalPose OptimalRelativePose(const Eigen::Vector2d& p_PL, const Eigen::Vector2d& p_PR,
                                const ArmMounting& mounting, double r_opt,
                                const OptimisationConfig& config);

// Rate of change of the optimal relative pose (x, y, psi) of OptimalRelativePose, in the current P
// held fixed, while the handles move over ground with v_PL, v_PR (velocities in W expressed in P):
// the velocity of the optimal pose itself, which the platform has to match to stay on it. Central
// differences over +-h [s] of handle motion. Never allocates or throws.
Eigen::Vector3d OptimalPoseRate(const Eigen::Vector2d& p_PL, const Eigen::Vector2d& p_PR,
                                const Eigen::Vector2d& v_PL, const Eigen::Vector2d& v_PR,
                                const ArmMounting& mounting, double r_opt,
                                const OptimisationConfig& config, double h = 0.002);

// Human arm workspace (Fig. 10): a semicircle of `radius` in front of the shoulder. Its inner
// region is the half annulus inner_radius_min <= rho <= inner_radius_max, |theta| <=
// inner_half_angle, in polar coordinates (rho, theta) about the shoulder with theta measured from
// the torso's forward direction. Handles outside the inner region are moved onto its border.
struct ArmWorkspaceConfig {
  double radius = 0.65;
  double inner_radius_min = 0.25;
  double inner_radius_max = 0.50;
  double inner_half_angle = 80.0 * M_PI / 180.0;  // [rad]
};

// Effective handle position in P: p_PE clamped onto the inner region of the arm workspace around
// shoulder p_PS, torso forward direction `forward` (angle in P [rad]). *moved tells whether it
// changed.
Eigen::Vector2d EffectiveHandle(const Eigen::Vector2d& p_PE, const Eigen::Vector2d& p_PS,
                                double forward, const ArmWorkspaceConfig& config, bool* moved);

}  // namespace tp
