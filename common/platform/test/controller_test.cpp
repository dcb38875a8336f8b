#include <gtest/gtest.h>

#include <random>

#include "common/platform/controller.hpp"

namespace tp {
namespace {

using Eigen::Vector3d;

TEST(PoseToVelocity, IsZeroInsideTheDeadBandAndContinuousAtItsBorder) {
  ControllerConfig c;
  bool db = false;
  EXPECT_EQ(PoseToVelocity(Vector3d(0.006, -0.006, 0.01), c, &db), Vector3d::Zero());
  EXPECT_TRUE(db);
  // Just outside in translation: K (|e| - db), pointing along e.
  const Vector3d v = PoseToVelocity(Vector3d(0.0, c.deadband_translation + 1e-4, 0.0), c, &db);
  EXPECT_FALSE(db);
  EXPECT_NEAR(v.y(), c.gain_translation * 1e-4, 1e-12);
  EXPECT_NEAR(v.x(), 0.0, 1e-15);
  // Far outside: the P law with the band subtracted.
  const Vector3d e(0.3, -0.4, -0.5);
  const Vector3d w = PoseToVelocity(e, c, &db);
  EXPECT_NEAR(w.head<2>().norm(), c.gain_translation * (0.5 - c.deadband_translation), 1e-12);
  EXPECT_NEAR(w.head<2>().normalized().dot(e.head<2>().normalized()), 1.0, 1e-12);
  EXPECT_NEAR(w.z(), -c.gain_rotation * (0.5 - c.deadband_rotation), 1e-12);
}

TEST(LimitVelocity, NeverExceedsItsBoundsAndKeepsTheDirection) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int k = 0; k < 10000; ++k) {
    const Vector3d v(u(rng), u(rng), u(rng));
    bool limited = false;
    const Vector3d out = LimitVelocity(v, 1.2, 0.9, &limited);
    EXPECT_LE(out.head<2>().norm(), 1.2 + 1e-12);
    EXPECT_LE(std::abs(out.z()), 0.9 + 1e-12);
    EXPECT_NEAR(std::atan2(out.y(), out.x()), std::atan2(v.y(), v.x()), 1e-12);
    EXPECT_EQ(limited, v.head<2>().norm() > 1.2 || std::abs(v.z()) > 0.9);
    if (!limited) {
      EXPECT_EQ(out, v);
    }
  }
}

TEST(LimitAcceleration, NeverExceedsItsBoundsOnRandomSequences) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const double dt = 0.004, a = 1.0, alpha = 2.0;
  Vector3d prev = Vector3d::Zero();
  int limited_count = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vector3d target(u(rng), u(rng), u(rng));
    bool limited = false;
    const Vector3d out = LimitAcceleration(target, prev, dt, a, alpha, &limited);
    EXPECT_LE((out - prev).head<2>().norm(), a * dt + 1e-12);
    EXPECT_LE(std::abs(out.z() - prev.z()), alpha * dt + 1e-12);
    limited_count += limited;
    prev = out;
  }
  EXPECT_GT(limited_count, 19000);
}

TEST(LimitAcceleration, ReachesAConstantTargetInTheMinimumTime) {
  const double dt = 0.004, a = 1.0;
  Vector3d v = Vector3d::Zero();
  const Vector3d target(0.6, 0.8, 0.0);  // |.| = 1 m/s: 1 s at 1 m/s^2
  int steps = 0;
  while ((v - target).norm() > 1e-12 && steps < 1000) {
    v = LimitAcceleration(target, v, dt, a, 1.0, nullptr);
    ++steps;
  }
  EXPECT_EQ(steps, 250);
}

}  // namespace
}  // namespace tp
