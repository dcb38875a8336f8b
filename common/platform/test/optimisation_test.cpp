#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/platform/optimisation.hpp"
#include "tp/platform_target_t.hpp"

namespace tp {
namespace {

using Eigen::Vector2d;
constexpr double kROpt = 0.42;
constexpr double kLink = 0.35;  // l2 = l3 (Tab. 1)

Vector2d Rot(const Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

// A point given in the optimal platform frame, expressed in the current P.
Vector2d InOptimal(const OptimalPose& o, const Vector2d& p) { return Vector2d(o.x, o.y) + Rot(p, o.psi); }
// A point of the current P expressed in the optimal platform frame.
Vector2d ToOptimal(const OptimalPose& o, const Vector2d& p) { return Rot(p - Vector2d(o.x, o.y), -o.psi); }

// q2 of eq. (5) for a handle at (x, y) in its arm base frame.
double Q2(double x, double y) {
  const double r = std::hypot(x, y);
  return std::atan2(y, x) + std::acos(r / (2 * kLink));
}

TEST(OptimalRelativePose, MatchesTheHandComputedSymmetricCase) {
  const ArmMounting m = SymmetricMounting(0.6, 0.25);
  const OptimalPose o = OptimalRelativePose({0.7, -0.2}, {0.7, 0.2}, m, kROpt, {});
  // |d| = 0.4, (|d| - d_P)/2 = -0.1, n_opt = sqrt(0.42^2 - 0.1^2) + 0.25 (eq. 20).
  const double n_opt = std::sqrt(0.42 * 0.42 - 0.01) + 0.25;
  EXPECT_NEAR(o.n_opt, n_opt, 1e-12);
  EXPECT_NEAR(o.x, 0.7 - n_opt, 1e-12);  // eq. (21)
  EXPECT_NEAR(o.y, 0.0, 1e-12);
  EXPECT_NEAR(o.psi, 0.0, 1e-12);
  EXPECT_EQ(o.flags, platform_target_t::FLAG_HANDLES_TOO_CLOSE);  // 0.4 m < d_P = 0.6 m
}

// The "done when": parallel to the handle line, centre on the perpendicular bisector,
// both handles on the r_opt circle of their arm base with equal q2 (the two arms mirror images).
TEST(OptimalRelativePose, PlacesThePlatformSymmetricallyWithBothHandlesOnTheROptCircle) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> hx(0.3, 1.0), hy(0.05, 0.5), noise(-0.15, 0.15),
      dP(0.3, 0.7), nP(0.0, 0.35);
  int checked = 0;
  for (int k = 0; k < 5000; ++k) {
    const ArmMounting m = SymmetricMounting(dP(rng), nP(rng));
    const Vector2d L(hx(rng), -hy(rng)), R(L.x() + noise(rng), hy(rng));
    const OptimalPose o = OptimalRelativePose(L, R, m, kROpt, {});
    if (o.flags & platform_target_t::FLAG_SQRT_CLAMPED) continue;
    ++checked;
    const Vector2d d = R - L, mid = 0.5 * (L + R);
    const Vector2d x_opt(std::cos(o.psi), std::sin(o.psi));
    EXPECT_NEAR(x_opt.dot(d.normalized()), 0.0, 1e-9) << "not parallel to the handle line";
    EXPECT_NEAR((Vector2d(o.x, o.y) - mid).dot(d.normalized()), 0.0, 1e-9) << "off the bisector";
    const Vector2d bl = InOptimal(o, m.p_PNl), br = InOptimal(o, m.p_PNr);
    EXPECT_NEAR((L - bl).norm(), kROpt, 1e-9);
    EXPECT_NEAR((R - br).norm(), kROpt, 1e-9);
    // Handles in the arm base frames (axes parallel to the optimal P); the left arm mirrored.
    const Vector2d l = ToOptimal(o, L) - m.p_PNl, r = ToOptimal(o, R) - m.p_PNr;
    EXPECT_GT(l.x(), 0);
    EXPECT_NEAR(Q2(r.x(), r.y()), Q2(l.x(), -l.y()), 1e-9) << "q2 differs";
    EXPECT_NEAR(o.n_opt, (ToOptimal(o, mid)).x(), 1e-9);
  }
  EXPECT_GT(checked, 4000);
}

TEST(OptimalRelativePose, HandlesAnyMountingThroughTheBaseFrame) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 2000; ++k) {
    ArmMounting m;
    m.p_PNl = Vector2d(0.2 + 0.1 * u(rng), -0.3 + 0.1 * u(rng));
    m.p_PNr = Vector2d(0.2 + 0.1 * u(rng), 0.3 + 0.1 * u(rng));
    const Vector2d L(0.7 + 0.2 * u(rng), -0.3 + 0.1 * u(rng)), R(0.7 + 0.2 * u(rng), 0.3 + 0.1 * u(rng));
    const OptimalPose o = OptimalRelativePose(L, R, m, kROpt, {});
    ASSERT_FALSE(o.flags & platform_target_t::FLAG_SQRT_CLAMPED);
    const Vector2d bl = InOptimal(o, m.p_PNl), br = InOptimal(o, m.p_PNr);
    EXPECT_NEAR((L - bl).norm(), kROpt, 1e-9);
    EXPECT_NEAR((R - br).norm(), kROpt, 1e-9);
    // Base line parallel to the handle line; mid-points on one normal.
    const Vector2d db = (br - bl).normalized(), dh = (R - L).normalized();
    EXPECT_NEAR(db.x() * dh.y() - db.y() * dh.x(), 0.0, 1e-9);
    EXPECT_NEAR((0.5 * (L + R) - 0.5 * (bl + br)).dot(dh), 0.0, 1e-9);
  }
}

TEST(OptimalRelativePose, TurnsWithTheHandleLine) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  for (double a : {-1.2, -0.3, 0.0, 0.4, 1.0}) {
    const Vector2d c(0.8, 0.1);
    const OptimalPose o =
        OptimalRelativePose(c + Rot({0, -0.25}, a), c + Rot({0, 0.25}, a), m, kROpt, {});
    EXPECT_NEAR(o.psi, a, 1e-12);
  }
}

TEST(OptimalRelativePose, CoincidentHandlesKeepTheHeading) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  const OptimalPose o = OptimalRelativePose({0.7, 0.05}, {0.7 + 1e-3, 0.05}, m, kROpt, {});
  EXPECT_TRUE(o.flags & platform_target_t::FLAG_HANDLES_COINCIDENT);
  EXPECT_TRUE(o.flags & platform_target_t::FLAG_HANDLES_TOO_CLOSE);
  EXPECT_EQ(o.psi, 0.0);
  const double lateral = (1e-3 - 0.4) / 2;  // each handle ~0.2 m inside its base
  const double n_base = std::sqrt(kROpt * kROpt - lateral * lateral);
  EXPECT_NEAR(o.x, 0.7005 - n_base - 0.2, 1e-12);
  EXPECT_NEAR(o.y, 0.05, 1e-12);
}

TEST(OptimalRelativePose, CrossedHandlesKeepThePlatformFacingTheOperator) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  // Left handle at y > 0, right at y < 0: eq. (19) alone would turn the platform round.
  const OptimalPose o = OptimalRelativePose({0.7, 0.1}, {0.7, -0.1}, m, kROpt, {});
  EXPECT_NEAR(o.psi, 0.0, 1e-12);
  EXPECT_TRUE(o.flags & platform_target_t::FLAG_HANDLES_TOO_CLOSE);
  // Signed distance -0.2: each handle 0.3 m across from its own base.
  EXPECT_NEAR(o.x, 0.7 - std::sqrt(kROpt * kROpt - 0.09) - 0.2, 1e-12);
}

TEST(OptimalRelativePose, ClampsANegativeRadicandAndFlagsUnreachableHandles) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  // Lateral offset (1.4 - 0.4)/2 = 0.5 > r_opt: radicand < 0, but reachable (0.5 < 0.68).
  OptimalPose o = OptimalRelativePose({0.6, -0.7}, {0.6, 0.7}, m, kROpt, {});
  EXPECT_EQ(o.flags, platform_target_t::FLAG_SQRT_CLAMPED);
  EXPECT_NEAR(o.x, 0.6 - 0.2, 1e-12);  // handles on the base line
  EXPECT_NEAR(o.n_opt, 0.2, 1e-12);
  // (2.0 - 0.4)/2 = 0.8 > reach 0.68.
  o = OptimalRelativePose({0.6, -1.0}, {0.6, 1.0}, m, kROpt, {});
  EXPECT_EQ(o.flags, int32_t{platform_target_t::FLAG_SQRT_CLAMPED} |
                         int32_t{platform_target_t::FLAG_HANDLES_TOO_FAR});
  EXPECT_TRUE(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.psi));
}

TEST(OptimalRelativePose, IsContinuousAcrossTheTooCloseBoundary) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  const OptimalPose a = OptimalRelativePose({0.7, -0.2 + 1e-7}, {0.7, 0.2 - 1e-7}, m, kROpt, {});
  const OptimalPose b = OptimalRelativePose({0.7, -0.2 - 1e-7}, {0.7, 0.2 + 1e-7}, m, kROpt, {});
  EXPECT_TRUE(a.flags & platform_target_t::FLAG_HANDLES_TOO_CLOSE);
  EXPECT_FALSE(b.flags & platform_target_t::FLAG_HANDLES_TOO_CLOSE);
  EXPECT_NEAR(a.x, b.x, 1e-6);
}

// The optimum is defined by the handle pair alone, so when both handles move as one rigid body
// (velocity v of the point c, yaw rate w) the optimal pose moves with that body: its origin at
// v + w x (p - c), its heading at w.
TEST(OptimalPoseRate, IsTheRigidMotionOfTheHandlePair) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  const Vector2d p_PL(0.85, -0.22), p_PR(0.8, 0.25), c(1.1, 0.05);
  const OptimalPose o = OptimalRelativePose(p_PL, p_PR, m, kROpt, {});
  for (const Vector2d& v : {Vector2d(0, 0), Vector2d(-0.4, 0.1), Vector2d(0.2, -0.3)}) {
    for (double w : {0.0, 0.8, -1.5}) {
      auto velocity = [&](const Vector2d& p) { return Vector2d(v - w * Vector2d(p.y() - c.y(), c.x() - p.x())); };
      const Eigen::Vector3d rate =
          OptimalPoseRate(p_PL, p_PR, velocity(p_PL), velocity(p_PR), m, kROpt, {});
      const Vector2d expected = velocity(Vector2d(o.x, o.y));
      EXPECT_NEAR(rate.x(), expected.x(), 1e-4) << "v " << v.transpose() << " w " << w;
      EXPECT_NEAR(rate.y(), expected.y(), 1e-4) << "v " << v.transpose() << " w " << w;
      EXPECT_NEAR(rate.z(), w, 1e-4) << "v " << v.transpose() << " w " << w;
    }
  }
}

TEST(ArmMounting, DerivesDpAndNpFromTheTwoBases) {
  const ArmMounting m = SymmetricMounting(0.5, 0.22);
  EXPECT_NEAR(m.d_P(), 0.5, 1e-15);
  EXPECT_NEAR(m.n_P(), 0.22, 1e-15);
}

// Fig. 10b: the inner region is left alone, the outer region is moved onto its border.
TEST(EffectiveHandle, LeavesTheInnerRegionAloneAndMovesTheOuterRegionOntoItsBorder) {
  ArmWorkspaceConfig c;  // inner: 0.25..0.5 m, +-80 deg
  const Vector2d S(1.0, -0.2);
  const double fwd = M_PI;  // operator faces -x_P
  bool moved = true;
  Vector2d in = S + Vector2d(-0.4, 0.05);
  EXPECT_EQ(EffectiveHandle(in, S, fwd, c, &moved), in);
  EXPECT_FALSE(moved);
  // Too close to the body (bent arm): pushed out along the same direction to 0.25 m.
  Vector2d near = S + Vector2d(-0.1, 0.0);
  Vector2d e = EffectiveHandle(near, S, fwd, c, &moved);
  EXPECT_TRUE(moved);
  EXPECT_NEAR((e - S).norm(), 0.25, 1e-12);
  EXPECT_NEAR((e - S).normalized().dot((near - S).normalized()), 1.0, 1e-12);
  // Arm stretched: pulled in to 0.5 m.
  Vector2d far = S + Vector2d(-0.6, -0.1);
  e = EffectiveHandle(far, S, fwd, c, &moved);
  EXPECT_NEAR((e - S).norm(), 0.5, 1e-12);
  EXPECT_NEAR((e - S).normalized().dot((far - S).normalized()), 1.0, 1e-12);
  // Beside the shoulder (95 deg off forward): turned onto the 80 deg edge, radius kept.
  const double a = fwd + 95 * M_PI / 180;
  Vector2d side = S + 0.4 * Vector2d(std::cos(a), std::sin(a));
  e = EffectiveHandle(side, S, fwd, c, &moved);
  EXPECT_NEAR((e - S).norm(), 0.4, 1e-12);
  EXPECT_NEAR(std::atan2((e - S).y(), (e - S).x()), fwd + 80 * M_PI / 180 - 2 * M_PI, 1e-9);
  // Handle on the shoulder: moved straight forward.
  e = EffectiveHandle(S, S, fwd, c, &moved);
  EXPECT_NEAR((e - (S + Vector2d(-0.25, 0))).norm(), 0.0, 1e-12);
}

// Fig. 11: bent arms put the platform farther from the hands, extended arms closer.
TEST(EffectiveHandle, BentArmsMoveThePlatformAwayAndExtendedArmsCloser) {
  const ArmMounting m = SymmetricMounting(0.4, 0.2);
  ArmWorkspaceConfig c;
  const double fwd = M_PI;
  const Vector2d Sl(1.25, -0.2), Sr(1.25, 0.2);  // shoulders in P, operator facing -x_P
  auto platform_x = [&](double reach, bool workspace) {
    const Vector2d L = Sl + Vector2d(-reach, 0), R = Sr + Vector2d(-reach, 0);
    const Vector2d Le = workspace ? EffectiveHandle(L, Sl, fwd, c, nullptr) : L;
    const Vector2d Re = workspace ? EffectiveHandle(R, Sr, fwd, c, nullptr) : R;
    const OptimalPose o = OptimalRelativePose(Le, Re, m, kROpt, {});
    return o.x - L.x();  // platform position relative to the hands along x_P
  };
  EXPECT_LT(platform_x(0.15, true), platform_x(0.15, false) - 0.05);  // a) bent: farther
  EXPECT_DOUBLE_EQ(platform_x(0.4, true), platform_x(0.4, false));    // b) neutral: unchanged
  EXPECT_GT(platform_x(0.6, true), platform_x(0.6, false) + 0.05);    // c) extended: closer
}

}  // namespace
}  // namespace tp
