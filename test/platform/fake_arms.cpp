#include "test/platform/fake_arms.hpp"

#include <algorithm>
#include <cmath>

namespace tp::platform_test {

haptic_state_t FakeArms::State(int8_t side, double x, double y, double psi) const {
  haptic_state_t m{};
  m.side = side;
  const Eigen::Vector2d p_WE = side == haptic_state_t::LEFT ? p_WL : p_WR;
  const Eigen::Vector2d p_PN = side == haptic_state_t::LEFT ? mounting.p_PNl : mounting.p_PNr;
  const double c = std::cos(psi), s = std::sin(psi);
  const Eigen::Vector2d d = p_WE - Eigen::Vector2d(x, y);
  const Eigen::Vector2d p_PE(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  m.p_PE_P[0] = p_PE.x();
  m.p_PE_P[1] = p_PE.y();
  m.p_PE_P[2] = handle_height;
  m.p_PN_P[0] = p_PN.x();
  m.p_PN_P[1] = p_PN.y();
  const Eigen::Vector2d n = p_PE - p_PN;
  m.p_NE_N[0] = n.x();
  m.p_NE_N[1] = n.y();
  m.p_WE_W[0] = p_WE.x();
  m.p_WE_W[1] = p_WE.y();
  m.p_WE_W[2] = handle_height;
  m.quat_WE[0] = 1;
  // eq. (5), (6) with l = 0.35 m (reach clamped to the arm's).
  const double l = 0.35, r = std::clamp(n.norm(), 1e-3, 2 * l);
  m.q2 = std::atan2(n.y(), n.x()) + std::acos(r / (2 * l));
  m.q3 = std::acos(std::clamp(1 - r * r / (2 * l * l), -1.0, 1.0)) + M_PI;
  m.r_opt = r_opt;
  m.manipulability = 1.0;
  return m;
}

void OptimalHandlesInP(const ArmMounting& m, double r_opt, double spacing, Eigen::Vector2d* p_PL,
                       Eigen::Vector2d* p_PR) {
  const double lateral = 0.5 * (spacing - m.d_P());
  const double forward = std::sqrt(r_opt * r_opt - lateral * lateral);
  *p_PL = m.p_PNl + Eigen::Vector2d(forward, -lateral);
  *p_PR = m.p_PNr + Eigen::Vector2d(forward, lateral);
}

}  // namespace tp::platform_test
