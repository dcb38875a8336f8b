#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "common/geometry/geometry.hpp"
#include "common/platform/wheel_kinematics.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

WheelGeometry Geometry() { return WheelGeometry{}; }

// Runs the coordinator with ideal wheels (measured = commanded) until the command settles.
WheelCommand Settle(SteeringCoordinator* sc, const Vector3d& v, int cycles = 2000) {
  WheelArray measured{};
  WheelCommand cmd;
  for (int k = 0; k < cycles; ++k) {
    cmd = sc->Update(v, measured, 0.004);
    measured = cmd.angle;
  }
  return cmd;
}

TEST(Sphere, RoundTripsAndMatchesTheRigidBodyWheelVelocities) {
  const WheelGeometry g = Geometry();
  const double kappa = DefaultKappa(g);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 0; k < 5000; ++k) {
    const Vector3d v(u(rng), u(rng), u(rng));
    const SphereVelocity s = ToSphere(v, kappa);
    EXPECT_GE(s.omega, 0);
    EXPECT_LE(std::abs(s.zeta), M_PI / 2 + 1e-15);
    EXPECT_LT((FromSphere(s, kappa) - v).norm(), 1e-12);
    for (const Vector2d& p : g.p_PW) {
      // eq. (11) against v_P + psidot x p.
      EXPECT_LT((WheelVelocity(s, p, kappa) - Vector2d(v.x() - v.z() * p.y(), v.y() + v.z() * p.x()))
                    .norm(),
                1e-12);
    }
  }
  // Pure translation: on the equator with omega = |v|; pure rotation: at a pole, |kappa omega| = |psidot|.
  SphereVelocity t = ToSphere(Vector3d(0.3, -0.4, 0), kappa);
  EXPECT_NEAR(t.zeta, 0, 1e-15);
  EXPECT_NEAR(t.omega, 0.5, 1e-15);
  SphereVelocity r = ToSphere(Vector3d(0, 0, -0.7), kappa);
  EXPECT_NEAR(r.zeta, -M_PI / 2, 1e-15);
  EXPECT_NEAR(kappa * r.omega, 0.7, 1e-15);
}

TEST(SteeringCoordinator, EveryWheelNormalMeetsTheInstantaneousCentreOfRotation) {
  const WheelGeometry g = Geometry();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int k = 0; k < 200; ++k) {
    SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
    const Vector3d v(u(rng), u(rng), u(rng) + (k % 2 ? 0.05 : -0.05));
    const WheelCommand cmd = Settle(&sc, v);
    ASSERT_LT((cmd.v_cmd - v).norm(), 1e-9);
    Vector2d icr;
    ASSERT_TRUE(InstantaneousCentre(cmd.v_cmd, &icr));
    for (int i = 0; i < kPlatformWheels; ++i) {
      const Vector2d heading(std::cos(cmd.angle[i]), std::sin(cmd.angle[i]));
      EXPECT_NEAR((icr - g.p_PW[i]).dot(heading), 0.0, 1e-9) << "wheel " << i;
      EXPECT_LE(std::abs(cmd.angle[i]), g.steer_angle_max);
    }
  }
}

TEST(SteeringCoordinator, PureTranslationGivesEqualSteeringAngles) {
  const WheelGeometry g = Geometry();
  for (double dir : {-2.5, -1.0, 0.0, 0.7, 1.57, 3.0}) {
    SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
    const WheelCommand cmd = Settle(&sc, Vector3d(0.4 * std::cos(dir), 0.4 * std::sin(dir), 0));
    for (int i = 0; i < kPlatformWheels; ++i) {
      EXPECT_NEAR(cmd.angle[i], cmd.angle[0], 1e-9);
      EXPECT_NEAR(cmd.speed[i], cmd.speed[0], 1e-9);
      EXPECT_NEAR(std::abs(cmd.speed[i]), 0.4, 1e-9);
      // The wheel's velocity vector is the commanded one (forward or driven backwards).
      EXPECT_NEAR(cmd.speed[i] * std::cos(cmd.angle[i]), 0.4 * std::cos(dir), 1e-9);
      EXPECT_NEAR(cmd.speed[i] * std::sin(cmd.angle[i]), 0.4 * std::sin(dir), 1e-9);
    }
  }
}

TEST(SteeringCoordinator, PureRotationGivesTangentialSteeringAngles) {
  const WheelGeometry g = Geometry();
  SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
  const double w = 0.8;
  const WheelCommand cmd = Settle(&sc, Vector3d(0, 0, w));
  for (int i = 0; i < kPlatformWheels; ++i) {
    const Vector2d heading(std::cos(cmd.angle[i]), std::sin(cmd.angle[i]));
    EXPECT_NEAR(heading.dot(g.p_PW[i].normalized()), 0.0, 1e-9);  // perpendicular to the radius
    // Speed = psidot |p_i|, in the sense of the rotation.
    const Vector2d vel = cmd.speed[i] * heading;
    EXPECT_NEAR((vel - w * Vector2d(-g.p_PW[i].y(), g.p_PW[i].x())).norm(), 0.0, 1e-9);
  }
}

TEST(SteeringCoordinator, ParksTheWheelsAlongXAfterResting) {
  const WheelGeometry g = Geometry();
  SteeringConfig c;
  c.park_after_s = 0.5;
  SteeringCoordinator sc(g, DefaultKappa(g), c);
  Settle(&sc, Vector3d(0, 0, 0.8));  // a rotation leaves the wheels tangential
  // Braking to rest: the wheels stay tangential while the platform stops, then rest.
  WheelCommand cmd = Settle(&sc, Vector3d::Zero(), 100);  // 0.4 s at 4 ms: not parked yet
  EXPECT_GT(std::abs(std::sin(cmd.angle[0])), 0.3);
  cmd = Settle(&sc, Vector3d::Zero(), 400);
  for (int i = 0; i < kPlatformWheels; ++i) {
    EXPECT_NEAR(std::sin(cmd.angle[i]), 0.0, 1e-9) << "wheel " << i;  // 0 or pi: along x_P
    EXPECT_EQ(cmd.speed[i], 0.0);
  }
  // Asked to translate along x_P now, it drives at once (no steering wait).
  WheelArray measured = cmd.angle;
  const WheelCommand go = sc.Update(Vector3d(-0.2, 0, 0), measured, 0.004);
  EXPECT_FALSE(go.steering_wait);
  EXPECT_NEAR(go.v_cmd.x(), -0.2, 1e-9);
}

TEST(SteeringCoordinator, WheelSetpointsMapBackToTheCommandedVelocity) {
  const WheelGeometry g = Geometry();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  const WheelArray ones{1, 1, 1, 1};
  for (int k = 0; k < 100; ++k) {
    SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
    const Vector3d v(u(rng), u(rng), u(rng));
    const WheelCommand cmd = Settle(&sc, v);
    Vector3d back;
    double residual = 1;
    ASSERT_TRUE(PlatformVelocityFromWheels(g, cmd.angle, cmd.speed, ones, &back, &residual));
    EXPECT_LT((back - v).norm(), 1e-9);
    EXPECT_LT(residual, 1e-9);
    // Still exact with one module missing.
    ASSERT_TRUE(PlatformVelocityFromWheels(g, cmd.angle, cmd.speed, {1, 0, 1, 1}, &back));
    EXPECT_LT((back - v).norm(), 1e-9);
  }
}

TEST(WheelAngleAndSpeed, DrivesBackwardsRatherThanTurningHalfRound) {
  double phi = 0, speed = 0;
  ASSERT_TRUE(WheelAngleAndSpeed(Vector2d(-0.5, 0), 0.0, 2.9, 1e-3, &phi, &speed));
  EXPECT_NEAR(phi, 0.0, 1e-15);
  EXPECT_NEAR(speed, -0.5, 1e-15);
  // 100 deg away: turn 80 deg the other way and reverse.
  const double a = 100 * M_PI / 180;
  ASSERT_TRUE(WheelAngleAndSpeed(Vector2d(std::cos(a), std::sin(a)), 0.0, 2.9, 1e-3, &phi, &speed));
  EXPECT_NEAR(phi, a - M_PI, 1e-12);
  EXPECT_NEAR(speed, -1.0, 1e-12);
  // Near the end of the range the candidate beyond it is not taken.
  ASSERT_TRUE(WheelAngleAndSpeed(Vector2d(std::cos(-3.0), std::sin(-3.0)), 2.8, 2.9, 1e-3, &phi, &speed));
  EXPECT_NEAR(phi, -3.0 + M_PI, 1e-12);
  EXPECT_LT(speed, 0);
  // Undefined direction: keep the angle, no speed.
  EXPECT_FALSE(WheelAngleAndSpeed(Vector2d(1e-5, 0), 0.3, 2.9, 1e-3, &phi, &speed));
  EXPECT_EQ(phi, 0.3);
  EXPECT_EQ(speed, 0);
}

TEST(SteeringCoordinator, ReversingDrivesBackwardsWithoutSteering) {
  const WheelGeometry g = Geometry();
  SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
  WheelCommand cmd = Settle(&sc, Vector3d(0.3, 0.1, 0.0));
  const WheelArray before = cmd.angle;
  WheelArray measured = cmd.angle;
  for (int k = 0; k < 500; ++k) {
    cmd = sc.Update(Vector3d(-0.3, -0.1, 0.0), measured, 0.004);
    measured = cmd.angle;
    for (int i = 0; i < kPlatformWheels; ++i) EXPECT_NEAR(cmd.angle[i], before[i], 1e-9);
  }
  EXPECT_LT((cmd.v_cmd - Vector3d(-0.3, -0.1, 0)).norm(), 1e-9);
}

// While the platform moves, every commanded configuration is admissible (all wheel normals meet
// in one point, or are parallel) and no commanded angle changes faster than the rate limit.
TEST(SteeringCoordinator, KeepsTheConfigurationAdmissibleAndRateLimitedWhileSteering) {
  const WheelGeometry g = Geometry();
  SteeringConfig c;
  const double dt = 0.004;
  SteeringCoordinator sc(g, DefaultKappa(g), c);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.7, 0.7);
  WheelArray measured{};
  WheelArray prev{};
  Vector3d v(0.3, 0, 0);
  int moving_cycles = 0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 150 == 0) v = Vector3d(u(rng), u(rng), u(rng));  // a new demand every 0.6 s
    const bool was_moving = std::abs(sc.omega()) >= c.rest_speed;
    const WheelCommand cmd = sc.Update(v, measured, dt);
    if (was_moving && k > 0) {
      ++moving_cycles;
      // Rate-limited, but for light wheels (SteeringConfig::flip_share), which may turn round, and
      // for wheels below twice that share turned round at the end of their range.
      const Vector3d uc = sc.configuration();
      const double kappa = DefaultKappa(g);
      WheelArray f{};
      for (int i = 0; i < kPlatformWheels; ++i)
        f[i] = Vector2d(uc.x() - kappa * g.p_PW[i].y() * uc.z(), uc.y() + kappa * g.p_PW[i].x() * uc.z()).norm();
      const double f_max = *std::max_element(f.begin(), f.end());
      for (int i = 0; i < kPlatformWheels; ++i) {
        if (f[i] < c.flip_share * f_max) continue;
        const bool turned_round = std::abs(cmd.angle[i] - prev[i]) > M_PI / 2;
        if (turned_round && f[i] < 2 * c.flip_share * f_max) continue;
        EXPECT_LE(std::abs(cmd.angle[i] - prev[i]), c.rate_limit * dt + 1e-12) << "cycle " << k;
      }
    }
    // Admissible: the normals of wheels 1..3 pass through the point where 0's and 1's meet.
    const Vector3d u3 = sc.configuration();
    if (std::abs(u3.z()) > 1e-9) {
      const double kappa = DefaultKappa(g);
      const Vector2d icr(-u3.y() / (kappa * u3.z()), u3.x() / (kappa * u3.z()));
      for (int i = 0; i < kPlatformWheels; ++i) {
        const Vector2d h(std::cos(cmd.angle[i]), std::sin(cmd.angle[i]));
        EXPECT_NEAR((icr - g.p_PW[i]).dot(h) / std::max(1.0, (icr - g.p_PW[i]).norm()), 0.0, 1e-9);
      }
    } else {
      for (int i = 1; i < kPlatformWheels; ++i) EXPECT_NEAR(std::sin(cmd.angle[i] - cmd.angle[0]), 0, 1e-9);
    }
    // The wheel velocities are those of one rigid-body motion: v_cmd (a light wheel, whose
    // steering error does not fully count, drives the projection on the heading it has: at most
    // the cosine of its error less).
    for (int i = 0; i < kPlatformWheels; ++i) {
      const Vector2d h(std::cos(cmd.angle[i]), std::sin(cmd.angle[i]));
      const Vector2d asked = WheelVelocity(cmd.v_cmd, g.p_PW[i]);
      EXPECT_LT((asked - asked.dot(h) * h).norm(), 1e-9);
      EXPECT_LE(std::abs(cmd.speed[i] - asked.dot(h)),
                asked.norm() * (1 - std::cos(cmd.angle[i] - measured[i])) + 1e-9);
      EXPECT_LE(std::abs(cmd.speed[i]), g.speed_max + 1e-12);
    }
    prev = cmd.angle;
    measured = cmd.angle;
  }
  EXPECT_GT(moving_cycles, 15000);
}

TEST(SteeringCoordinator, TurnsFromRestAtTheSteeringRateAndSlowsWhileTheWheelsLag) {
  const WheelGeometry g = Geometry();
  SteeringConfig c;
  c.align_speed = 0;  // every steering error counts in full, at any speed
  const double dt = 0.004;
  SteeringCoordinator sc(g, DefaultKappa(g), c);
  sc.Reset({0, 0, 0, 0});
  // Sideways demand from straight wheels at rest: the command turns at the steering rate (not in
  // one jump), and the platform drives only the part of the demand along the configuration so far.
  const Vector3d v(0, 0.5, 0);
  WheelCommand cmd = sc.Update(v, {0, 0, 0, 0}, dt);
  for (int i = 0; i < kPlatformWheels; ++i) EXPECT_LE(std::abs(cmd.angle[i]), c.rate_limit * dt + 1e-12);
  EXPECT_GE(cmd.v_cmd.dot(v), 0.0);
  EXPECT_LT(cmd.v_cmd.norm(), 0.5 * std::sin(c.rate_limit * dt) + 1e-9);
  // Ideal wheels: aligned after the 90 deg turn, then full speed. The steps on the sphere are
  // halved until they respect the rate: between rate_limit / 2 and rate_limit.
  int cycles = 1;
  while (std::abs(cmd.v_cmd.y() - 0.5) > 1e-9 && cycles < 1000) {
    cmd = sc.Update(v, cmd.angle, dt);
    ++cycles;
  }
  EXPECT_GE(cycles * dt, 0.5 * M_PI / c.rate_limit - dt);
  EXPECT_LE(cycles * dt, M_PI / c.rate_limit + dt);
  // Wheels lagging their command half-way between the stop and full-speed errors: half speed.
  WheelArray measured{};
  for (int i = 0; i < kPlatformWheels; ++i) {
    measured[i] = cmd.angle[i] - std::copysign(0.5 * (c.align_full_error + c.align_stop_error), cmd.angle[i]);
  }
  cmd = sc.Update(v, measured, dt);
  EXPECT_TRUE(cmd.steering_wait);
  EXPECT_NEAR(cmd.v_cmd.norm(), 0.25, 1e-9);
  // Lagging beyond the stop error: held.
  for (double& m : measured) m = 0;
  cmd = sc.Update(v, measured, dt);
  EXPECT_TRUE(cmd.steering_wait);
  EXPECT_EQ(cmd.v_cmd, Vector3d::Zero());
}

// A demand that keeps changing its direction (the target swinging with the operator) while the
// wheels steer at a finite rate: the platform still gets going. (Jumping to each new demand at rest
// and waiting for the wheels to get there held it still for as long as the demand kept changing.)
TEST(SteeringCoordinator, GetsGoingWhenTheDemandKeepsChangingDirection) {
  const WheelGeometry g = Geometry();
  SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
  const double dt = 0.004, wheel_rate = g.steer_rate_max;
  WheelArray measured{};
  double travelled = 0;
  for (int k = 0; k < 500; ++k) {  // 2 s; the demand turns by 90 deg every 0.2 s
    const double dir = (k / 50) % 2 ? 0.8 : 0.8 - M_PI / 2;
    const WheelCommand cmd = sc.Update(Vector3d(0.3 * std::cos(dir), 0.3 * std::sin(dir), 0), measured, dt);
    for (int i = 0; i < kPlatformWheels; ++i) {  // wheels turning at their top rate
      measured[i] += std::clamp(cmd.angle[i] - measured[i], -wheel_rate * dt, wheel_rate * dt);
    }
    travelled += cmd.v_cmd.head<2>().norm() * dt;
  }
  EXPECT_GT(travelled, 0.3);  // of 0.6 m asked for (jumping and waiting: 0.17 m)
}

// Unwinding (SteeringConfig::unwind_angle): the wheels keep away from the end of their steering
// range where that is cheap. Ideal wheels steering at their top rate throughout.
struct WheelRig {
  explicit WheelRig(const SteeringConfig& c) : sc(Geometry(), DefaultKappa(Geometry()), c) {}
  WheelCommand Run(const Vector3d& v, double seconds) {
    const double dt = 0.004, rate = Geometry().steer_rate_max;
    WheelCommand cmd;
    for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
      cmd = sc.Update(v, measured, dt);
      for (int i = 0; i < kPlatformWheels; ++i)
        measured[i] += std::clamp(cmd.angle[i] - measured[i], -rate * dt, rate * dt);
    }
    return cmd;
  }
  double MaxAngle() const {
    double m = 0;
    for (double a : measured) m = std::max(m, std::abs(a));
    return m;
  }
  SteeringCoordinator sc;
  WheelArray measured{};
};

Vector3d Translation(double speed, double deg) {
  return Vector3d(speed * std::cos(deg * M_PI / 180), speed * std::sin(deg * M_PI / 180), 0);
}

TEST(SteeringCoordinator, UnwindsTheWheelsWhereThatIsCheap) {
  SteeringConfig off;
  off.unwind_angle = 0;
  const SteeringConfig on;
  ASSERT_GE(on.unwind_angle, M_PI / 2);
  // Slow, travelling at 60 deg, asked for 140 deg: without unwinding the wheels turn the short way
  // (80 deg) on to 140 deg, 26 deg from the end of their range; with it the long way (100 deg)
  // back to -40 deg and the platform drives backwards. Both end up moving as asked.
  for (const SteeringConfig& c : {off, on}) {
    WheelRig rig(c);
    rig.Run(Translation(0.1, 60), 2.0);
    const WheelCommand cmd = rig.Run(Translation(0.1, 140), 2.0);
    EXPECT_LT((cmd.v_cmd - Translation(0.1, 140)).norm(), 1e-9);
    if (c.unwind_angle > 0) {
      EXPECT_NEAR(rig.measured[0], -40 * M_PI / 180, 1e-6);
      EXPECT_LT(cmd.speed[0], 0);
    } else {
      EXPECT_NEAR(rig.measured[0], 140 * M_PI / 180, 1e-6);
      EXPECT_GT(cmd.speed[0], 0);
    }
  }
  // Fast, the travel direction swept round by 150 deg: the wheels follow through 150 deg (turning
  // them round would stop the platform), then at rest they are turned round on the spot.
  for (const SteeringConfig& c : {off, on}) {
    WheelRig rig(c);
    rig.Run(Translation(0.6, 0), 1.0);
    for (int d = 0; d >= -150; d -= 2) rig.Run(Translation(0.6, d), 0.05);
    EXPECT_NEAR(rig.MaxAngle(), 150 * M_PI / 180, 1e-6);  // not restricted while fast
    rig.Run(Vector3d::Zero(), 2.0);
    if (c.unwind_angle > 0) {
      EXPECT_NEAR(rig.MaxAngle(), 30 * M_PI / 180, 1e-6);  // -150 deg turned round to 30 deg
      // ... so going on round (to -190 deg, beyond the range) needs no stop.
      bool stopped = false;
      rig.Run(Translation(0.3, -150), 1.0);
      for (int d = -150; d >= -190; d -= 2) {
        const WheelCommand cmd = rig.Run(Translation(0.3, d), 0.05);
        stopped = stopped || cmd.v_cmd.norm() < 0.1;
      }
      EXPECT_FALSE(stopped);
    } else {
      EXPECT_NEAR(rig.MaxAngle(), 150 * M_PI / 180, 1e-6);  // left where they were
    }
  }
}

// Forwards or backwards: a demand that swings across the right angle to the configuration every
// cycle (88 and 92 deg from it, as a P term does at the end of a turn) keeps the way chosen
// first; deciding afresh each cycle drove the configuration forwards and backwards by turns,
// steering it to and fro.
TEST(SteeringCoordinator, ADemandAtRightAnglesDoesNotFlipForwardsAndBackwards) {
  WheelRig rig{SteeringConfig{}};
  rig.Run(Translation(0.3, 0), 1.0);
  for (int k = 0; k < 100; ++k) {
    rig.Run(Translation(0.3, k % 2 ? 88 : 92), 0.004);
    EXPECT_GT(rig.sc.omega(), 0) << "cycle " << k;
  }
}

// At rest while a motion is asked, wound wheels (at -110 deg, past the unwinding angle) are not
// jumped round to the narrower range's side with the platform held by the alignment gate until
// they are there: the configuration steps towards the demand at the steering rate (here the long
// way, 133 deg, into the unwinding range, driving backwards) and the platform drives the demand's
// projection meanwhile, at rest only as the configuration passes the right angle to it. With
// nothing asked they are turned round on the spot.
TEST(SteeringCoordinator, AtRestWhileAMotionIsAskedTheWheelsStepAndThePlatformDrives) {
  const double dt = 0.004, rate = Geometry().steer_rate_max;
  for (const bool asked : {true, false}) {
    SteeringConfig c;
    WheelRig rig(c);
    rig.Run(Translation(0.6, 0), 1.0);
    for (int d = 0; d >= -110; d -= 2) rig.Run(Translation(0.6, d), 0.05);
    ASSERT_NEAR(rig.measured[0], -110 * M_PI / 180, 1e-6);
    if (!asked) {
      rig.Run(Vector3d::Zero(), 1.5);
      EXPECT_NEAR(rig.measured[0], 70 * M_PI / 180, 1e-6);  // turned round: -110 + 180
      continue;
    }
    rig.Run(Translation(0.005, -110), 0.2);  // at rest, a motion asked along the wheels
    const Vector3d demand = Translation(0.3, -157);
    WheelArray prev = rig.measured;
    double slow_s = 0;
    WheelCommand cmd;
    for (int k = 0; k < static_cast<int>(1.5 / dt); ++k) {
      cmd = rig.sc.Update(demand, rig.measured, dt);
      for (int i = 0; i < kPlatformWheels; ++i) {
        EXPECT_LE(std::abs(cmd.angle[i] - prev[i]), c.rate_limit * dt + 1e-9) << "cycle " << k;
        prev[i] = cmd.angle[i];
        rig.measured[i] += std::clamp(cmd.angle[i] - rig.measured[i], -rate * dt, rate * dt);
      }
      EXPECT_GE(cmd.v_cmd.dot(demand), -1e-12);
      slow_s += cmd.v_cmd.norm() < 0.01 ? dt : 0.0;
    }
    EXPECT_LT(slow_s, 0.1);
    EXPECT_LT((cmd.v_cmd - demand).norm(), 1e-9);
    EXPECT_NEAR(rig.measured[0], 23 * M_PI / 180, 1e-6);
  }
}

// The travel direction turns on past the end of the wheels' range (to 200 deg): the platform does
// not creep on along the last direction the range allows (16 deg short at 166 deg, at 0.96 of the
// speed, for as long as the demand stays); it stops, turns the wheels round and drives as asked.
TEST(SteeringCoordinator, PastTheEndOfTheRangeItTurnsTheWheelsRoundInsteadOfCreeping) {
  for (const double unwind : {0.0, SteeringConfig{}.unwind_angle}) {
    SteeringConfig c;
    c.unwind_angle = unwind;
    WheelRig rig(c);
    rig.Run(Translation(0.3, 0), 1.0);
    for (int d = 0; d <= 200; d += 2) rig.Run(Translation(0.3, d), 0.02);
    const WheelCommand cmd = rig.Run(Translation(0.3, 200), 3.0);
    EXPECT_LT((cmd.v_cmd - Translation(0.3, 200)).norm(), 1e-9) << "unwind_angle " << unwind;
    EXPECT_LT(rig.MaxAngle(), Geometry().steer_angle_max + 1e-9);
  }
}

// The travel direction of a translation turns on past the end of the range at 60 deg/s, at
// 0.4 m/s: every wheel has to turn round by pi. They turn round together while the platform
// moves, each driving the projection of its velocity on its heading: the wheels stay parallel
// with equal speeds (an admissible translation, no wheel dragged sideways), what they realise
// never points against the demand (v cos^2 of their common error), and it is below 1 cm/s only
// while they pass the right angle. Without turning round while moving (flip_share 0) the
// platform brakes to rest and the wheels turn round there.
struct TurnRoundRun {
  double slow_s = 0;         // time the realised speed was below 1 cm/s [s]
  double worst_misfit = 0;   // of the wheel velocity vectors against one platform velocity [m/s]
  double worst_along = 1e9;  // realised velocity . demand / |demand| [m/s]
  double max_angle = 0;
  double travelled = 0;      // along the demand [m]
  bool braked = false;
};
TurnRoundRun TurnPastTheRange(double flip_share) {
  SteeringConfig c;
  c.flip_share = flip_share;
  WheelRig rig(c);
  rig.Run(Translation(0.4, 0), 1.0);
  const WheelGeometry g = Geometry();
  const double dt = 0.004, rate = g.steer_rate_max;
  TurnRoundRun r;
  for (int k = 0; k < static_cast<int>(4.0 / dt); ++k) {
    const double deg = std::min(200.0, 60.0 * k * dt);
    const WheelCommand cmd = rig.sc.Update(Translation(0.4, deg), rig.measured, dt);
    Vector3d realised;
    double misfit = 0;
    EXPECT_TRUE(PlatformVelocityFromWheels(g, rig.measured, cmd.speed, {1, 1, 1, 1}, &realised, &misfit));
    r.travelled += realised.dot(Translation(1.0, deg)) * dt;
    r.slow_s += realised.head<2>().norm() < 0.01 ? dt : 0.0;
    r.worst_misfit = std::max(r.worst_misfit, misfit);
    r.worst_along = std::min(r.worst_along, realised.dot(Translation(1.0, deg)));
    r.braked = r.braked || cmd.braking;
    for (int i = 0; i < kPlatformWheels; ++i) {
      rig.measured[i] += std::clamp(cmd.angle[i] - rig.measured[i], -rate * dt, rate * dt);
      r.max_angle = std::max(r.max_angle, std::abs(cmd.angle[i]));
    }
  }
  return r;
}

TEST(SteeringCoordinator, TurnsTheWheelsOfATranslationRoundTogetherWhileMoving) {
  const TurnRoundRun off = TurnPastTheRange(0.0);
  EXPECT_TRUE(off.braked);
  const TurnRoundRun on = TurnPastTheRange(SteeringConfig{}.flip_share);
  EXPECT_FALSE(on.braked);
  EXPECT_LT(on.slow_s, 0.2);
  EXPECT_LT(on.worst_misfit, 1e-9);
  EXPECT_GT(on.worst_along, -1e-9);
  EXPECT_LE(on.max_angle, Geometry().steer_angle_max + 1e-9);
  // Of the 1.6 m asked for in the 4 s, braking to rest and turning there lost 0.31 m; turning
  // round while moving 0.25 m.
  EXPECT_GT(on.travelled, off.travelled + 0.04);
}

// Slow, with the wheels at 95 deg, a demand at -75 deg: driving backwards would take them to
// 105 deg, past the unwinding angle, so the configuration turns the long way round (170 deg).
// Meanwhile the platform drives the demand's projection on the configuration, which is the other
// way along it: it reverses through rest at the wheels' acceleration and then moves with the
// demand (at rest only while the configuration passes the right angle to it), instead of
// standing until the configuration is within 90 deg of the demand (80 deg of turning: about
// 0.5 s at the 2.8 rad/s steering rate).
TEST(SteeringCoordinator, DrivesTheProjectionOfADemandBehindTheConfiguration) {
  const WheelGeometry g = Geometry();
  SteeringConfig c;
  c.accel_max = 2.0;  // as PlatformCycle sets it
  WheelRig rig(c);
  rig.Run(Translation(0.2, 95), 2.0);
  ASSERT_NEAR(rig.measured[0], 95 * M_PI / 180, 1e-6);
  const double dt = 0.004, rate = g.steer_rate_max;
  const Vector3d demand = Translation(0.2, -75);
  double omega_prev = rig.sc.omega(), slow_s = 0, worst_along_after_rest = 1e9;
  bool rested = false;
  for (int k = 0; k < static_cast<int>(2.0 / dt); ++k) {
    const WheelCommand cmd = rig.sc.Update(demand, rig.measured, dt);
    EXPECT_LE(std::abs(rig.sc.omega() - omega_prev), std::max(c.accel_max, g.accel_max) * dt + 1e-9);
    omega_prev = rig.sc.omega();
    rested = rested || cmd.v_cmd.norm() < 1e-9;
    if (rested) worst_along_after_rest = std::min(worst_along_after_rest, cmd.v_cmd.dot(demand));
    slow_s += cmd.v_cmd.head<2>().norm() < 0.01 ? dt : 0.0;
    for (int i = 0; i < kPlatformWheels; ++i)
      rig.measured[i] += std::clamp(cmd.angle[i] - rig.measured[i], -rate * dt, rate * dt);
  }
  EXPECT_TRUE(rested);
  EXPECT_GE(worst_along_after_rest, 0.0);
  EXPECT_LT(slow_s, 0.1);
  EXPECT_LT((rig.sc.Update(demand, rig.measured, dt).v_cmd - demand).norm(), 1e-9);
  EXPECT_NEAR(rig.measured[0], -75 * M_PI / 180, 1e-6);  // the long way round, within range
}

// Turning a wheel round while moving (SteeringConfig::flip_share). Analytic case: the platform
// rotates at 0.5 rad/s about a centre that circles the rear-left wheel (radius 0.12 m, one turn
// in 4 s), so that wheel's direction winds on by a full turn every 4 s while its speed stays at
// 0.06 m/s, a sixth of the fastest wheel's. Followed continuously it runs out of range every few
// seconds; the platform stops there without turning round on the way, and never with it.
struct OrbitRun {
  double longest_stop_s = 0, max_angle = 0, turn_rounds = 0;
  double worst_misfit = 0;  // the turning wheel's velocity error against the configuration [m/s]
};
OrbitRun RunTheOrbit(double flip_share) {
  SteeringConfig c;
  c.flip_share = flip_share;
  if (flip_share == 0) c.align_speed = 0;  // the steering before issue 20
  const WheelGeometry g = Geometry();
  SteeringCoordinator sc(g, DefaultKappa(g), c);
  const double dt = 0.004, rate = g.steer_rate_max, psi_dot = 0.5;
  const Vector2d wheel = g.p_PW[2];
  WheelArray measured{}, prev{};
  OrbitRun r;
  double stop_s = 0;
  for (int k = 0; k < static_cast<int>(20.0 / dt); ++k) {
    const double a = 2 * M_PI * k * dt / 4.0;
    const Vector2d centre = wheel + 0.12 * Vector2d(std::cos(a), std::sin(a));
    // Rotation about `centre`: the velocity of P's origin is psi_dot x (0 - centre).
    const Vector3d v(psi_dot * centre.y(), -psi_dot * centre.x(), psi_dot);
    const WheelCommand cmd = sc.Update(v, measured, dt);
    prev = measured;
    for (int i = 0; i < kPlatformWheels; ++i) {
      measured[i] += std::clamp(cmd.angle[i] - measured[i], -rate * dt, rate * dt);
      r.max_angle = std::max({r.max_angle, std::abs(cmd.angle[i]), std::abs(measured[i])});
    }
    if (std::abs(cmd.angle[2] - prev[2]) > M_PI / 2) ++r.turn_rounds;
    if (k * dt < 1.0) continue;  // getting going
    stop_s = cmd.v_cmd.norm() < 0.05 ? stop_s + dt : 0.0;
    r.longest_stop_s = std::max(r.longest_stop_s, stop_s);
    // What the turning wheel drives along its heading, against what the configuration asks of it.
    const Vector2d asked = WheelVelocity(cmd.v_cmd, wheel);
    const Vector2d driven = cmd.speed[2] * Vector2d(std::cos(prev[2]), std::sin(prev[2]));
    r.worst_misfit = std::max(r.worst_misfit, (asked - driven).norm());
  }
  return r;
}

TEST(SteeringCoordinator, TurnsALightWheelRoundWhileMovingInsteadOfStopping) {
  const OrbitRun off = RunTheOrbit(0.0);
  EXPECT_GT(off.longest_stop_s, 0.2);  // stopped to turn the wheel round at rest
  const OrbitRun on = RunTheOrbit(SteeringConfig{}.flip_share);
  EXPECT_LT(on.longest_stop_s, 1e-9);
  EXPECT_GE(on.turn_rounds, 3);  // about one turn-round per 2 s of winding
  EXPECT_LE(on.max_angle, Geometry().steer_angle_max + 1e-9);
  // Driving the projection on its heading, the turning wheel misdirects at most its own speed
  // (psi_dot times its 0.12 m from the centre).
  EXPECT_LE(on.worst_misfit, 0.5 * 0.12 + 1e-6);
}

// steering.align_speed: a wheel slower than align_speed counts with its steering error in proportion
// to its speed. One wheel 1.2 rad off its command, the others aligned, 0.5 m/s asked along x_P: with
// every error in full the platform is held; with align_speed 0.2 m/s it drives at the speed s * 0.5
// where the gate allows the error, s = (0.5 - 1.2 * 2.5 s) / 0.4 (align_full_error 0.1, align_stop_error
// 0.5), so s = 0.5 / 3.4; and the wrong wheel drives the projection on its heading, cos(1.2) of it.
TEST(SteeringCoordinator, ASlowWheelOffItsCommandSlowsThePlatformInsteadOfHoldingIt) {
  const WheelGeometry g = Geometry();
  const WheelArray measured{1.2, 0, 0, 0};
  const Vector3d v(0.5, 0, 0);
  SteeringConfig full;
  full.align_speed = 0;
  SteeringCoordinator held(g, DefaultKappa(g), full);
  held.Reset(measured);
  const WheelCommand h = held.Update(v, measured, 0.004);
  EXPECT_TRUE(h.steering_wait);
  EXPECT_EQ(h.v_cmd, Vector3d::Zero());
  EXPECT_EQ(h.gate_wheel, 0);

  SteeringConfig slow;
  ASSERT_EQ(slow.align_speed, 0.2);
  ASSERT_EQ(slow.align_full_error, 0.1);
  ASSERT_EQ(slow.align_stop_error, 0.5);
  SteeringCoordinator sc(g, DefaultKappa(g), slow);
  sc.Reset(measured);
  const WheelCommand c = sc.Update(v, measured, 0.004);
  const double s = 0.5 / 3.4;
  EXPECT_TRUE(c.steering_wait);
  EXPECT_NEAR(c.v_cmd.x(), s * 0.5, 1e-7);
  EXPECT_NEAR(c.v_cmd.y(), 0.0, 1e-12);
  EXPECT_EQ(c.gate_wheel, 0);
  EXPECT_NEAR(c.speed[0], s * 0.5 * std::cos(1.2), 1e-7);
  for (int i = 1; i < kPlatformWheels; ++i) EXPECT_NEAR(c.speed[i], s * 0.5, 1e-7);
}

TEST(SteeringCoordinator, ScalesDownSoNoWheelExceedsItsSpeedLimit) {
  WheelGeometry g = Geometry();
  g.speed_max = 0.5;
  SteeringCoordinator sc(g, DefaultKappa(g), SteeringConfig{});
  const Vector3d v(0.4, 0.0, 1.5);
  const WheelCommand cmd = Settle(&sc, v);
  EXPECT_TRUE(cmd.speed_limited);
  double fastest = 0;
  for (double s : cmd.speed) fastest = std::max(fastest, std::abs(s));
  EXPECT_NEAR(fastest, 0.5, 1e-9);
  // Same direction on the sphere: the motion is scaled, not bent.
  EXPECT_NEAR(cmd.v_cmd.normalized().dot(v.normalized()), 1.0, 1e-9);
}

TEST(PlatformVelocityFromWheels, ReportsTheMisfitOfANonAdmissibleConfiguration) {
  const WheelGeometry g = Geometry();
  Vector3d v;
  double residual = 0;
  // Three wheels straight ahead, one sideways: no rigid motion fits.
  ASSERT_TRUE(PlatformVelocityFromWheels(g, {0, 0, 0, M_PI / 2}, {0.5, 0.5, 0.5, 0.5},
                                         {1, 1, 1, 1}, &v, &residual));
  EXPECT_GT(residual, 0.1);
  EXPECT_FALSE(PlatformVelocityFromWheels(g, {0, 0, 0, 0}, {1, 1, 1, 1}, {0, 0, 1, 0}, &v));
  EXPECT_EQ(v, Vector3d::Zero());
}

}  // namespace
}  // namespace tp
