#pragma once
// Test support: HAPTIC_<S>_STATE messages of two arms whose handles are held fixed in W while the
// platform moves underneath (so p_PE_P follows the true platform pose), as the haptic arm
// controllers would report them with the operator standing still.
#include <Eigen/Core>

#include "common/platform/optimisation.hpp"
#include "tp/haptic_state_t.hpp"

namespace tp::platform_test {

struct FakeArms {
  ArmMounting mounting = SymmetricMounting(0.4, 0.2);  // arm bases in P
  double r_opt = 0.42;
  Eigen::Vector2d p_WL{0.62, -0.2};  // handle positions in W [m]
  Eigen::Vector2d p_WR{0.62, 0.2};
  double handle_height = 0.9;        // [m], irrelevant to the platform

  // The state of arm `side` (haptic_state_t::LEFT/RIGHT) with the platform at X_WP = (x, y, psi).
  haptic_state_t State(int8_t side, double x, double y, double psi) const;
};

// Handle positions in P for a symmetric mounting `m` that put both handles at r_opt with
// mirror-symmetric arms (the optimum of eq. 17-22) for a handle spacing `spacing` [m].
void OptimalHandlesInP(const ArmMounting& m, double r_opt, double spacing, Eigen::Vector2d* p_PL,
                       Eigen::Vector2d* p_PR);

}  // namespace tp::platform_test
