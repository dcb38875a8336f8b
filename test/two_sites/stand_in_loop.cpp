#include "test/two_sites/stand_in_loop.hpp"

#include <algorithm>
#include <cmath>

namespace tp::two_sites {

double WallForce(const LoopModel& m, double x_hand) {
  const double penetration = x_hand - m.wall_x_m;
  return penetration > 0 ? m.wall_stiffness_N_m * penetration : 0.0;
}

void AdmittanceStep(const LoopModel& m, double f_operator, double f_hand, double dt, double* x,
                    double* v) {
  const double a = (f_operator - f_hand - m.damping_Ns_m * *v) / m.mass_kg;
  *v += a * dt;
  *x += *v * dt;
}

double PhaseCrossover(double mass_kg, double damping_Ns_m, double round_trip_s) {
  // atan(w M / B) + w T rises monotonically from 0 to above pi/2 on (0, pi / (2 T)].
  double lo = 0, hi = M_PI / (2 * round_trip_s);
  for (int i = 0; i < 200; ++i) {
    const double w = 0.5 * (lo + hi);
    (std::atan(w * mass_kg / damping_Ns_m) + w * round_trip_s < M_PI / 2 ? lo : hi) = w;
  }
  return 0.5 * (lo + hi);
}

double CriticalDamping(double mass_kg, double stiffness_N_m, double round_trip_s) {
  if (round_trip_s <= 0) return 0;
  auto gain = [&](double b) {
    const double w = PhaseCrossover(mass_kg, b, round_trip_s);
    return stiffness_N_m / (w * std::hypot(w * mass_kg, b));
  };
  // The gain at the crossover falls monotonically with B: bisect on log B.
  double lo = 1e-6, hi = 1e7;
  for (int i = 0; i < 200; ++i) {
    const double b = std::sqrt(lo * hi);
    (gain(b) > 1 ? lo : hi) = b;
  }
  return std::sqrt(lo * hi);
}

double PeakToPeak(const std::vector<double>& x, size_t begin, size_t end) {
  end = std::min(end, x.size());
  if (begin >= end) return 0;
  const auto [mn, mx] = std::minmax_element(x.begin() + begin, x.begin() + end);
  return *mx - *mn;
}

}  // namespace tp::two_sites
