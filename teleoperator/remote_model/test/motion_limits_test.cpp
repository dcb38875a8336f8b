#include <gtest/gtest.h>

#include "teleoperator/remote_model/motion_limits.hpp"

namespace tp::remote {
namespace {

TEST(TrackStep, ReachesAStillTargetInMinimumTimeWithoutOvershootOrLimitViolation) {
  const AxisLimits lim{0.8, 2.0};
  const double dt = 0.001;
  for (double target : {0.05, 0.3, 1.0, -2.0}) {
    double q = 0, v = 0, v_prev = 0;
    int steps = 0;
    while (std::abs(q - target) > 1e-6 && steps < 100000) {
      TrackStep(target, 0.0, lim, dt, &q, &v);
      ASSERT_LE(std::abs(v), lim.max_velocity + 1e-12);
      ASSERT_LE(std::abs(v - v_prev), lim.max_acceleration * dt + 1e-12);
      // Never beyond the target (the discrete braking curve may leave well under a micrometre).
      ASSERT_LE(q * (target > 0 ? 1 : -1), std::abs(target) + 1e-6);
      v_prev = v;
      ++steps;
    }
    // Minimum-time (bang-bang) profile: triangle if D < v^2/a, else trapezoid.
    const double D = std::abs(target), vm = lim.max_velocity, a = lim.max_acceleration;
    const double t_min = D < vm * vm / a ? 2 * std::sqrt(D / a) : D / vm + vm / a;
    EXPECT_NEAR(steps * dt, t_min, 0.02 * t_min + 5 * dt) << "target " << target;
    // It stays there.
    for (int i = 0; i < 100; ++i) TrackStep(target, 0.0, lim, dt, &q, &v);
    EXPECT_NEAR(q, target, 1e-9);
    EXPECT_NEAR(v, 0.0, 1e-9);
  }
}

TEST(TrackStep, FollowsARampWithoutSteadyStateError) {
  const AxisLimits lim{1.0, 5.0};
  const double dt = 0.001, speed = 0.3;
  double q = 0, v = 0;
  // The target is given at the start of each step; the reference meets it at the step's end.
  for (int i = 0; i < 3000; ++i) TrackStep(0.2 + speed * i * dt, speed, lim, dt, &q, &v);
  EXPECT_NEAR(q, 0.2 + speed * 3000 * dt, 1e-9);
  EXPECT_NEAR(v, speed, 1e-6);
}

TEST(TrackStep, TreatsNonFiniteTargetsAsAStop) {
  const AxisLimits lim{1.0, 1.0};
  double q = 0, v = 0.5;
  TrackStep(NAN, 0.0, lim, 0.01, &q, &v);
  EXPECT_NEAR(v, 0.49, 1e-12);
}

TEST(StopStep, DeceleratesAtTheLimitAndHolds) {
  const AxisLimits lim{2.0, 4.0};
  const double dt = 0.001, v0 = 1.2;
  double q = 0, v = v0;
  int steps = 0;
  while (v != 0.0) {
    StopStep(lim, dt, &q, &v);
    ++steps;
  }
  EXPECT_NEAR(steps * dt, v0 / lim.max_acceleration, 2 * dt);
  EXPECT_NEAR(q, v0 * v0 / (2 * lim.max_acceleration), v0 * dt);
  const double q_stop = q;
  for (int i = 0; i < 100; ++i) StopStep(lim, dt, &q, &v);
  EXPECT_EQ(q, q_stop);
}

TEST(LimitPlanarVelocity, ClampsSpeedAndAccelerationAndFlagsIt) {
  const PlanarLimits lim{1.0, 2.0, 1.0, 3.0};
  unsigned flags = 0;
  PlanarVelocity v = LimitPlanarVelocity({3.0, 4.0, 5.0}, {}, lim, 0.01, &flags);
  EXPECT_NEAR(std::hypot(v.vx, v.vy), 0.02, 1e-12);  // accel-limited step along (0.6, 0.8)
  EXPECT_NEAR(v.vy / v.vx, 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(v.psi_dot, 0.03, 1e-12);
  EXPECT_EQ(flags, kPlanarSpeedLimited | kPlanarAccelLimited);
  for (int i = 0; i < 1000; ++i) v = LimitPlanarVelocity({3.0, 4.0, 5.0}, v, lim, 0.01, &flags);
  EXPECT_NEAR(std::hypot(v.vx, v.vy), 1.0, 1e-12);
  EXPECT_NEAR(v.psi_dot, 1.0, 1e-12);
  v = LimitPlanarVelocity({NAN, 0, 0}, {0.01, 0, 0}, lim, 0.01, &flags);
  EXPECT_EQ(v.vx, 0.0);
}

TEST(LowPassAlpha, GivesTheFirstOrderStepResponse) {
  const double dt = 0.001, fc = 10.0, alpha = LowPassAlpha(fc, dt);
  double y = 0;
  const double tau = 1.0 / (2 * M_PI * fc);
  const int n = static_cast<int>(std::round(tau / dt * 3));
  for (int i = 0; i < n; ++i) y += alpha * (1.0 - y);
  EXPECT_NEAR(y, 1.0 - std::exp(-n * dt / tau), 1e-12);
  EXPECT_EQ(LowPassAlpha(0.0, dt), 1.0);
}

}  // namespace
}  // namespace tp::remote
