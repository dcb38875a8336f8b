// The stand-in delay loop's model: the stability boundary against closed forms and the Nyquist
// condition, and a delayed simulation that grows below the boundary and decays above it.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <deque>

#include "test/two_sites/stand_in_loop.hpp"

namespace tp::two_sites {
namespace {

TEST(StandInLoopTest, CriticalDampingWithoutMassIsTwoKTOverPi) {
  for (double k : {100.0, 1000.0, 5000.0}) {
    for (double t : {0.01, 0.1, 0.3}) {
      EXPECT_NEAR(CriticalDamping(1e-9, k, t), 2 * k * t / M_PI, 1e-6 * k * t) << k << " " << t;
    }
  }
  EXPECT_EQ(CriticalDamping(3, 1000, 0), 0);
}

TEST(StandInLoopTest, CriticalDampingPutsTheLoopOnTheNyquistPoint) {
  const double mass = 3, k = 1000, t = 0.1;
  const double b = CriticalDamping(mass, k, t);
  const double w = PhaseCrossover(mass, b, t);
  const std::complex<double> s(0, w);
  const std::complex<double> loop = k * std::exp(-s * t) / (s * (mass * s + b));
  EXPECT_NEAR(loop.real(), -1.0, 1e-6);  // L(jw) = -1: the characteristic equation has a root on jw
  EXPECT_NEAR(loop.imag(), 0.0, 1e-6);
  // More delay or stiffness needs more damping; more mass (at this delay) too.
  EXPECT_GT(CriticalDamping(mass, k, 0.2), b);
  EXPECT_GT(CriticalDamping(mass, 2 * k, t), b);
  EXPECT_GT(CriticalDamping(2 * mass, k, t), b);
}

// Simulates the loop at 1 kHz with half the round trip each way, starting at the equilibrium of
// push_N and releasing with push_N + step_N; returns last/first peak-to-peak over 1 s windows.
double GrowthRatio(double damping, double round_trip_s, double run_s = 6) {
  LoopModel m;
  m.damping_Ns_m = damping;
  const double dt = 1e-3;
  const int half = static_cast<int>(std::lround(round_trip_s / 2 / dt));
  double x = m.wall_x_m + m.push_N / m.wall_stiffness_N_m, v = 0;
  std::deque<double> forward(half, x), back(half, WallForce(m, x));
  std::vector<double> xs;
  for (int i = 0; i < static_cast<int>(run_s / dt); ++i) {
    back.push_back(WallForce(m, forward.front()));
    forward.pop_front();
    const double f_hand = back.front();
    back.pop_front();
    AdmittanceStep(m, m.push_N + m.step_N, f_hand, dt, &x, &v);
    forward.push_back(x);
    xs.push_back(x);
  }
  const size_t w = static_cast<size_t>(1.0 / dt);
  return PeakToPeak(xs, xs.size() - w, xs.size()) / PeakToPeak(xs, 0, w);
}

TEST(StandInLoopTest, TheDelayedLoopGrowsBelowTheBoundaryAndDecaysAboveIt) {
  const double t = 0.1;
  const double b = CriticalDamping(3, 1000, t);
  EXPECT_NEAR(b, 79.1, 0.5);  // see docs/two_sites.md
  EXPECT_GT(GrowthRatio(0.85 * b, t), 1.5);
  EXPECT_LT(GrowthRatio(1.2 * b, t), 0.1);
  EXPECT_LT(GrowthRatio(2.0 * b, t), 1e-3);  // the damping the two-site test uses
  // Without delay the same stiff wall is stable even with a tenth of the damping.
  EXPECT_LT(GrowthRatio(0.1 * b, 0.002), 0.1);
}

TEST(StandInLoopTest, WallPushesOnlyWhenTouched) {
  LoopModel m;
  EXPECT_EQ(WallForce(m, -0.01), 0);
  EXPECT_EQ(WallForce(m, 0), 0);
  EXPECT_DOUBLE_EQ(WallForce(m, 0.004), 4.0);
}

}  // namespace
}  // namespace tp::two_sites
