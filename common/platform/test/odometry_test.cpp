#include <gtest/gtest.h>

#include <cmath>

#include "common/geometry/geometry.hpp"
#include "common/platform/odometry.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Exact wheel angles and speeds of a rigid motion v (in P).
void WheelsOf(const WheelGeometry& g, const Vector3d& v, WheelArray* angle, WheelArray* speed) {
  for (int i = 0; i < kPlatformWheels; ++i) {
    const Vector2d w = WheelVelocity(v, g.p_PW[i]);
    (*angle)[i] = std::atan2(w.y(), w.x());
    (*speed)[i] = w.norm();
  }
}

TEST(PoseEstimator, IntegratesAConstantTwistAlongTheAnalyticArc) {
  const WheelGeometry g;
  PoseEstimator est(g, FusionConfig{});
  est.Reset(1.0, -0.5, 0.3);
  const Vector3d v(0.4, 0.1, 0.5);  // in P
  WheelArray angle{}, speed{};
  WheelsOf(g, v, &angle, &speed);
  const double dt = 0.004, T = 4.0;
  for (int k = 0; k < static_cast<int>(T / dt + 0.5); ++k) est.Predict(angle, speed, {1, 1, 1, 1}, dt);
  // Exact: p(T) = p0 + integral R(psi0 + w t) v_xy dt.
  const double w = v.z(), psi0 = 0.3;
  const double psi = psi0 + w * T;
  const double ix = (std::sin(psi) - std::sin(psi0)) / w, iy = (-std::cos(psi) + std::cos(psi0)) / w;
  const double x = 1.0 + ix * v.x() - iy * v.y();
  const double y = -0.5 + iy * v.x() + ix * v.y();
  EXPECT_NEAR(est.x(), x, 1e-5);
  EXPECT_NEAR(est.y(), y, 1e-5);
  EXPECT_NEAR(est.psi(), WrapAngle(psi), 1e-9);
  EXPECT_LT((est.v_P() - v).norm(), 1e-12);
  EXPECT_NEAR(est.v_W().x(), std::cos(est.psi()) * v.x() - std::sin(est.psi()) * v.y(), 1e-12);
}

TEST(PoseEstimator, FirstTrackedPoseInitialisesAndLaterOnesPullWithTheTimeConstant) {
  const WheelGeometry g;
  FusionConfig c;
  c.time_constant_s = 0.3;
  PoseEstimator est(g, c);
  EXPECT_FALSE(est.initialised());
  est.FuseTracking(2.0, 1.0, 0.5, 0.0, 0.004);
  EXPECT_TRUE(est.initialised());
  EXPECT_EQ(est.x(), 2.0);
  EXPECT_EQ(est.psi(), 0.5);
  // A 10 cm offset decays as exp(-t/tau) while the platform stands still.
  const double dt = 0.004;
  for (int k = 0; k < 75; ++k) est.FuseTracking(2.1, 1.0, 0.5, 0.0, dt);  // 0.3 s
  EXPECT_NEAR(2.1 - est.x(), 0.1 * std::exp(-1.0), 1e-9);
  // A jump beyond reset_distance snaps.
  est.FuseTracking(3.0, 1.0, 0.5, 0.0, dt);
  EXPECT_EQ(est.x(), 3.0);
}

TEST(PoseEstimator, CompensatesTrackingLatencyWithTheOdometryVelocity) {
  const WheelGeometry g;
  PoseEstimator est(g, FusionConfig{});
  const Vector3d v(0.5, 0.0, 0.0);
  WheelArray angle{}, speed{};
  WheelsOf(g, v, &angle, &speed);
  const double dt = 0.004, latency = 0.1;
  double true_x = 0;
  est.FuseTracking(0, 0, 0, 0, dt);
  for (int k = 0; k < 1000; ++k) {
    true_x += v.x() * dt;
    est.Predict(angle, speed, {1, 1, 1, 1}, dt);
    // The tracker reports where the platform was `latency` ago, 2 % scale error in odometry aside.
    est.FuseTracking(true_x - v.x() * latency, 0, 0, latency, dt);
  }
  EXPECT_NEAR(est.x(), true_x, 1e-9);
}

TEST(PoseEstimator, RemovesOdometryDriftWhileTrackingIsFresh) {
  const WheelGeometry g;
  PoseEstimator est(g, FusionConfig{});
  WheelArray angle{}, speed{};
  WheelsOf(g, Vector3d(0.5, 0, 0), &angle, &speed);
  for (double& s : speed) s *= 1.05;  // wheels report 5 % too fast
  const double dt = 0.004;
  double true_x = 0;
  est.FuseTracking(0, 0, 0, 0, dt);
  for (int k = 0; k < 2500; ++k) {  // 10 s, 5 m
    true_x += 0.5 * dt;
    est.Predict(angle, speed, {1, 1, 1, 1}, dt);
    est.FuseTracking(true_x, 0, 0, 0, dt);
  }
  // Steady state error of a complementary filter with a rate bias b: b tau = 0.025 * 0.3.
  EXPECT_NEAR(est.x() - true_x, 0.025 * 0.3, 1e-3);
}

}  // namespace
}  // namespace tp
