#include "common/kinematics/vishard7.hpp"

#include <gtest/gtest.h>

#include <random>

#include <Eigen/SVD>

namespace tp {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Test-side rotations, built with AngleAxis (independent of the library's helpers).
Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
Eigen::Matrix3d Yzx(double a, double b, double g) {
  return Rot(Eigen::Vector3d::UnitY(), a) * Rot(Eigen::Vector3d::UnitZ(), b) *
         Rot(Eigen::Vector3d::UnitX(), g);
}
double RotationError(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}
// Rotation vector of R (log map).
Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

struct Sampler {
  explicit Sampler(uint32_t seed) : rng(seed) {}
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  // A pose in the default admissible set: the half annulus r in [r_min, r_max], x >= 0, z within
  // the linear-axis stroke, |beta| < 60 deg, alpha and gamma within a turn.
  void Pose(const Vishard7Model& m, Eigen::Vector3d* p, Eigen::Matrix3d* R, Eigen::Vector3d* e) {
    const double r = U(m.r_min + 1e-6, m.r_max - 1e-6);
    const double phi = U(-M_PI / 2 + 1e-6, M_PI / 2 - 1e-6);
    const double k = m.lead_m_per_rev / (2 * M_PI);
    const double z = U(k * m.q_min[0] + 1e-6, k * m.q_max[0] - 1e-6);
    *p = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    *e = Eigen::Vector3d(U(-M_PI + 1e-6, M_PI - 1e-6), U(-59.9 * kDeg, 59.9 * kDeg),
                         U(-M_PI + 1e-6, M_PI - 1e-6));
    *R = Yzx((*e)[0], (*e)[1], (*e)[2]);
  }
  Vector7d Q(const Vishard7Model& m) {
    Vector7d q;
    for (int i = 0; i < 7; ++i) q[i] = U(m.q_min[i], m.q_max[i]);
    return q;
  }
  std::mt19937 rng;
};

TEST(Vishard7, ForwardOfInverseIsIdentityOnTenThousandRandomReachablePoses) {
  const Vishard7Model m;
  Sampler s(12345);
  for (int i = 0; i < 10000; ++i) {
    Eigen::Vector3d p, e;
    Eigen::Matrix3d R;
    s.Pose(m, &p, &R, &e);
    const IkResult ik = InverseKinematics(m, p, R, Vector7d::Zero());
    ASSERT_EQ(ik.flags, 0u) << "reachable pose flagged, sample " << i << " p=" << p.transpose();
    ASSERT_TRUE((ik.q.array() >= m.q_min.array()).all() && (ik.q.array() <= m.q_max.array()).all());
    const Eigen::Isometry3d X = ForwardKinematics(m, ik.q);
    ASSERT_LT((X.translation() - p).norm(), 1e-12) << i;
    ASSERT_LT(RotationError(X.linear(), R), 1e-12) << i;
    ASSERT_LT((ik.p_NE_N - p).norm(), 1e-12);
    ASSERT_LT(RotationError(ik.R_NE, R), 1e-12);
  }
}

TEST(Vishard7, InverseOfForwardRecoversTheDecoupledJointAnglesIncludingTheWristTurns) {
  const Vishard7Model m;
  Sampler s(777);
  for (int i = 0; i < 10000; ++i) {
    Eigen::Vector3d p, e;
    Eigen::Matrix3d R;
    s.Pose(m, &p, &R, &e);
    Vector7d q = InverseKinematics(m, p, R, Vector7d::Zero()).q;
    // Put the wrist anywhere in its +-2 turn range; the hint (previous solution) selects the turn.
    q[4] = s.U(m.q_min[4] + 0.01, m.q_max[4] - 0.01);
    q[6] = s.U(m.q_min[6] + 0.01, m.q_max[6] - 0.01);
    const Eigen::Isometry3d X = ForwardKinematics(m, q);
    Vector7d hint = q;
    hint[4] += s.U(-0.5, 0.5);
    hint[6] += s.U(-0.5, 0.5);
    const IkResult ik = InverseKinematics(m, X.translation(), X.linear(), hint);
    ASSERT_LT((ik.q - q).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
}

TEST(Vishard7, InverseFunctionIsThePapersEquations4To10) {
  const Vishard7Model m;
  const double l = m.l2;
  Sampler s(99);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3d p, e;
    Eigen::Matrix3d R;
    s.Pose(m, &p, &R, &e);
    const double x = p.x(), y = p.y(), z = p.z(), r2 = x * x + y * y;
    const IkResult ik = InverseKinematics(m, p, R, Vector7d::Zero());
    EXPECT_NEAR(ik.q[0], 2 * M_PI / 0.01 * z, 1e-9);                                        // (4)
    EXPECT_NEAR(ik.q[1], std::atan2(y, x) + std::acos(r2 / (2 * l * std::sqrt(r2))), 1e-12);  // (5)
    EXPECT_NEAR(ik.q[2] + 2 * M_PI, std::acos(1 - r2 / (2 * l * l)) + M_PI, 1e-12);          // (6)
    EXPECT_NEAR(ik.q[3], m.q4_0 - (ik.q[1] + ik.q[2]), 1e-12);
    EXPECT_NEAR(ik.q[4], e[0], 1e-12);               // (8)
    EXPECT_NEAR(ik.q[5], -e[1] + M_PI / 2, 1e-12);   // (9)
    EXPECT_NEAR(ik.q[6], e[2], 1e-12);               // (10)
  }
}

TEST(Vishard7, GeometricJacobianMatchesFiniteDifferences) {
  const Vishard7Model m;
  Sampler s(5);
  const double h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const Vector7d q = s.Q(m);
    const Matrix67d J = GeometricJacobian(m, q);
    const Eigen::Isometry3d X0 = ForwardKinematics(m, q);
    for (int j = 0; j < 7; ++j) {
      Vector7d qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Isometry3d Xp = ForwardKinematics(m, qp), Xm = ForwardKinematics(m, qm);
      const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::Vector3d w = Log(Xp.linear() * Xm.linear().transpose()) / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, j) - v).norm(), 1e-7) << "joint " << j + 1;
      EXPECT_LT((J.block<3, 1>(3, j) - w).norm(), 1e-7) << "joint " << j + 1;
    }
    (void)X0;
  }
}

TEST(Vishard7, ScaraJacobianOfEquation12MatchesFiniteDifferences) {
  const Vishard7Model m;
  Sampler s(6);
  const double h = 1e-6;
  for (int i = 0; i < 1000; ++i) {
    const Vector7d q = s.Q(m);
    const Eigen::Matrix2d J = ScaraJacobian(m, q[1], q[2]);
    for (int j = 0; j < 2; ++j) {
      Vector7d qp = q, qm = q;
      qp[1 + j] += h;
      qm[1 + j] -= h;
      const Eigen::Vector2d d = (ForwardKinematics(m, qp).translation().head<2>() -
                                 ForwardKinematics(m, qm).translation().head<2>()) / (2 * h);
      EXPECT_LT((J.col(j) - d).norm(), 1e-8);
    }
    const Eigen::Matrix2d Js = ScaledScaraJacobian(m, q[1], q[2]);
    EXPECT_LT((Js.col(0) - J.col(0) * m.qd_max[1]).norm(), 1e-12);  // eq. (16)
    EXPECT_LT((Js.col(1) - J.col(1) * m.qd_max[2]).norm(), 1e-12);
  }
}

TEST(Vishard7, EulerRatesOfEquation7MatchFiniteDifferencesOfTheBodyAngularVelocity) {
  Sampler s(8);
  const double h = 1e-6;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d e(s.U(-3, 3), s.U(-1.2, 1.2), s.U(-3, 3));
    const Eigen::Vector3d w_E(s.U(-2, 2), s.U(-2, 2), s.U(-2, 2));
    // Body angular velocity w_E: R(t) = R0 Exp(w_E t). Euler angles of R(+-h) by extraction.
    const Eigen::Matrix3d R0 = Yzx(e[0], e[1], e[2]);
    const Eigen::Vector3d ep =
        EulerYzxFromRotation(R0 * Rot(w_E, w_E.norm() * h), e[0], e[2]);
    const Eigen::Vector3d em =
        EulerYzxFromRotation(R0 * Rot(w_E, -w_E.norm() * h), e[0], e[2]);
    const Eigen::Vector3d rates = (ep - em) / (2 * h);
    EXPECT_LT((EulerRateMatrix(e[1], e[2]) * w_E - rates).norm(), 1e-6);
    EXPECT_LT((BodyRateMatrix(e[1], e[2]) * EulerRateMatrix(e[1], e[2]) -
               Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(Vishard7, InverseVelocityMatchesFiniteDifferencesOfTheInverseFunction) {
  const Vishard7Model m;
  Sampler s(9);
  const double h = 1e-6;
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d p, e;
    Eigen::Matrix3d R;
    s.Pose(m, &p, &R, &e);
    const Eigen::Vector3d v(s.U(-1, 1), s.U(-1, 1), s.U(-1, 1));
    const Eigen::Vector3d w_E(s.U(-3, 3), s.U(-3, 3), s.U(-3, 3));
    const Vector7d q = InverseKinematics(m, p, R, Vector7d::Zero()).q;
    const IkResult ip = InverseKinematics(m, p + v * h, R * Rot(w_E, w_E.norm() * h), q);
    const IkResult im = InverseKinematics(m, p - v * h, R * Rot(w_E, -w_E.norm() * h), q);
    if (ip.flags || im.flags) continue;  // a sample on the boundary
    const Vector7d fd = (ip.q - im.q) / (2 * h);
    bool singular = true;
    const Vector7d qd = InverseVelocity(m, q, v, w_E, &singular);
    EXPECT_FALSE(singular);
    EXPECT_LT((qd - fd).cwiseAbs().maxCoeff(), 2e-4 * (1 + fd.cwiseAbs().maxCoeff())) << i;
    // Round trip through the geometric Jacobian: J qd reproduces (v, w) in N.
    Eigen::Matrix<double, 6, 1> twist = GeometricJacobian(m, q) * qd;
    EXPECT_LT((twist.head<3>() - v).norm(), 1e-9);
    EXPECT_LT((twist.tail<3>() - R * w_E).norm(), 1e-9);
  }
}

TEST(Vishard7, AxesOfJoints4To7IntersectInTheHandlePoint) {
  const Vishard7Model m;
  Sampler s(10);
  for (int i = 0; i < 200; ++i) {
    const Vector7d q = s.Q(m);
    const auto F = JointFrames(m, q);
    const Eigen::Vector3d pE = ForwardKinematics(m, q).translation();
    EXPECT_LT((F[7].translation() - pE).norm(), 1e-12);
    EXPECT_LT(RotationError(F[7].linear(), ForwardKinematics(m, q).linear()), 1e-12);
    // Axis of joint 4: z of frame 4; joint 5: y of frame 5; joint 6: z of frame 6; joint 7: x.
    const Eigen::Vector3d axes[4] = {F[3].linear().col(2), F[4].linear().col(1),
                                     F[5].linear().col(2), F[6].linear().col(0)};
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d d = pE - F[3 + j].translation();
      EXPECT_LT((d - d.dot(axes[j]) * axes[j]).norm(), 1e-12) << "joint " << j + 4;
    }
    EXPECT_NEAR((F[2].translation() - F[1].translation()).norm(), m.l2, 1e-12);
    EXPECT_NEAR((F[3].translation() - F[2].translation()).norm(), m.l3, 1e-12);
  }
}

TEST(Vishard7, ManipulabilityDependsOnQ3OnlyAndIsTheSmallestSingularValue) {
  const Vishard7Model m;
  Sampler s(11);
  for (int i = 0; i < 1000; ++i) {
    const double q3 = s.U(m.q_min[2], m.q_max[2]);
    const double ref = Manipulability(m, q3);
    const double q2 = s.U(-M_PI, M_PI);
    const Eigen::Matrix2d Js = ScaledScaraJacobian(m, q2, q3);
    Eigen::JacobiSVD<Eigen::Matrix2d> svd(Js);
    EXPECT_NEAR(svd.singularValues().minCoeff(), ref, 1e-12);
    EXPECT_NEAR(SmallestSingularValue(Js), ref, 1e-12);
  }
}

TEST(Vishard7, ManipulabilityIsHighestOnTheCircleROptOfFigure8) {
  const Vishard7Model m;
  const ManipulabilityOptimum o = ComputeManipulabilityOptimum(m);
  EXPECT_NEAR(o.r_opt, 0.42, 0.005);       // Fig. 8: r_opt = 42 cm
  EXPECT_NEAR(o.sigma, 1.1, 0.01);         // Table 2: horizontal velocity 1.1 m/s
  // Brute force over the reachable positions (the map of Fig. 8), with Eigen's SVD.
  double best = -1, best_r = 0;
  for (double x = 0.0; x <= 0.7; x += 0.002) {
    for (double y = -0.7; y <= 0.7; y += 0.002) {
      const double r = std::hypot(x, y);
      if (r < m.r_min || r > m.r_max) continue;
      const IkResult ik = InverseKinematics(m, Eigen::Vector3d(x, y, 0), Eigen::Matrix3d::Identity(),
                                            Vector7d::Zero());
      Eigen::JacobiSVD<Eigen::Matrix2d> svd(ScaledScaraJacobian(m, ik.q[1], ik.q[2]));
      const double sigma = svd.singularValues().minCoeff();
      EXPECT_LE(sigma, o.sigma + 1e-12);
      if (sigma > best) {
        best = sigma;
        best_r = r;
      }
    }
  }
  EXPECT_NEAR(best_r, o.r_opt, 0.003);
  EXPECT_NEAR(best, o.sigma, 1e-4);
}

TEST(Vishard7, ROptIsComputedFromTheConfiguredSpeedLimits) {
  Vishard7Model m;
  m.qd_max[1] = m.qd_max[2] = 2.0;  // equal scaling: the optimum of two equal links is r = l
  const ManipulabilityOptimum o = ComputeManipulabilityOptimum(m);
  double best = -1, best_q3 = 0;
  for (double q3 = m.q_min[2]; q3 <= m.q_max[2]; q3 += 1e-5) {
    const double sigma = Eigen::JacobiSVD<Eigen::Matrix2d>(ScaledScaraJacobian(m, 0.3, q3))
                             .singularValues().minCoeff();
    if (sigma > best) {
      best = sigma;
      best_q3 = q3;
    }
  }
  EXPECT_NEAR(o.q3, best_q3, 1e-4);
  EXPECT_NEAR(o.r_opt, 0.35, 1e-4);
  const ManipulabilityOptimum def = ComputeManipulabilityOptimum(Vishard7Model{});
  EXPECT_GT(def.r_opt, o.r_opt + 0.05);  // a faster elbow moves the circle outwards
}

TEST(Vishard7, TargetOnTheBaseAxisIsClampedToTheInnerRadiusAlongTheHintDirection) {
  const Vishard7Model m;
  const Vector7d hint = InverseKinematics(m, Eigen::Vector3d(0.2, 0.2, 0), Eigen::Matrix3d::Identity(),
                                          Vector7d::Zero()).q;
  const IkResult ik = InverseKinematics(m, Eigen::Vector3d(0, 0, 0.05), Eigen::Matrix3d::Identity(), hint);
  EXPECT_TRUE(ik.q.allFinite());
  EXPECT_TRUE(ik.flags & kIkClamped);
  EXPECT_TRUE(ik.flags & kIkSingular);
  EXPECT_NEAR(ik.p_NE_N.head<2>().norm(), m.r_min, 1e-12);
  EXPECT_NEAR(std::atan2(ik.p_NE_N.y(), ik.p_NE_N.x()), M_PI / 4, 1e-9);
  EXPECT_LT((ForwardKinematics(m, ik.q).translation() - ik.p_NE_N).norm(), 1e-12);
}

TEST(Vishard7, ApproachingSingularitiesGivesContinuousFiniteJointAngles) {
  const Vishard7Model m;
  // (a) radially into the base axis, (b) out beyond the stretched arm, (c) the wrist towards
  // beta = 90 deg, (d) beta = -90 deg. Steps of 0.1 mm / 0.01 deg: q must change by at most a few
  // steps' worth.
  struct Path {
    Eigen::Vector3d p0, p1;
    double b0, b1;
  };
  const Path paths[] = {{{0.3, 0.1, 0}, {0, 0, 0}, 0, 0},
                        {{0.3, 0.1, 0}, {1.2, 0.4, 0}, 0, 0},
                        {{0.4, 0, 0}, {0.4, 0, 0}, 0, M_PI / 2},
                        {{0.4, 0, 0}, {0.4, 0, 0}, 0, -M_PI / 2 - 0.3}};
  for (const Path& path : paths) {
    Vector7d prev = InverseKinematics(m, path.p0, Yzx(0.3, path.b0, -0.2), Vector7d::Zero()).q;
    const int n = 10000;
    uint32_t seen = 0;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      const Eigen::Vector3d p = (1 - t) * path.p0 + t * path.p1;
      const double b = (1 - t) * path.b0 + t * path.b1;
      const IkResult ik = InverseKinematics(m, p, Yzx(0.3, b, -0.2), prev);
      ASSERT_TRUE(ik.q.allFinite());
      seen |= ik.flags;
      const double dp = ((path.p1 - path.p0) / n).norm(), db = std::abs(path.b1 - path.b0) / n;
      // rad per step: SCARA <= dp / (l sin(q3/2)) at the inner radius, wrist ~ db.
      EXPECT_LT((ik.q.segment<6>(1) - prev.segment<6>(1)).cwiseAbs().maxCoeff(),
                40 * dp + 2 * db + 1e-12) << i;
      EXPECT_LT(std::abs(ik.q[0] - prev[0]), 1e-9 + 1.5 * dp / m.MetresPerRadian());
      prev = ik.q;
    }
    EXPECT_TRUE(seen & kIkClamped);
    EXPECT_TRUE(seen & kIkSingular);
  }
}

TEST(Vishard7, WristSingularityBetaNinetyDegreesIsClampedToTheQ6Limit) {
  const Vishard7Model m;
  for (double beta : {M_PI / 2, -M_PI / 2}) {
    const IkResult ik = InverseKinematics(m, Eigen::Vector3d(0.4, 0, 0), Yzx(0.4, beta, 0.1),
                                          Vector7d::Zero());
    EXPECT_TRUE(ik.q.allFinite());
    EXPECT_TRUE(ik.flags & kIkSingular);
    EXPECT_NEAR(ik.q[5], beta > 0 ? m.q_min[5] : m.q_max[5], 1e-12);
    EXPECT_LT(RotationError(ik.R_NE, ForwardKinematics(m, ik.q).linear()), 1e-12);
    bool singular = false;
    EXPECT_TRUE(InverseVelocity(m, ik.q, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(1, 1, 1),
                                &singular).allFinite());
  }
  // beta = k pi/2 with even k is regular: Rz(pi) is reachable exactly.
  const IkResult ik = InverseKinematics(m, Eigen::Vector3d(0.4, 0, 0), Yzx(0, M_PI, 0), Vector7d::Zero());
  EXPECT_EQ(ik.flags, 0u);
  EXPECT_LT(RotationError(ForwardKinematics(m, ik.q).linear(), Yzx(0, M_PI, 0)), 1e-12);
}

TEST(Vishard7, UnreachableTargetsAreClampedToTheNearestAdmissiblePoseAndFlagged) {
  const Vishard7Model m;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Outside the 0.69 m radius: to the same direction on the boundary.
  IkResult ik = InverseKinematics(m, Eigen::Vector3d(1.5, 0.5, 0), I, Vector7d::Zero());
  EXPECT_TRUE(ik.flags & kIkClamped);
  EXPECT_TRUE(ik.flags & kIkWorkspace);
  EXPECT_LT((ik.p_NE_N - Eigen::Vector3d(1.5, 0.5, 0).normalized() * m.r_max).norm(), 1e-12);
  // Behind the base (x < 0): to the half-plane edge.
  ik = InverseKinematics(m, Eigen::Vector3d(-0.1, 0.4, 0), I, Vector7d::Zero());
  EXPECT_TRUE(ik.flags & kIkWorkspace);
  EXPECT_NEAR(ik.p_NE_N.x(), 0.0, 1e-12);
  EXPECT_NEAR(ik.p_NE_N.y(), std::hypot(-0.1, 0.4), 1e-12);
  // Above the linear-axis stroke: to the top of the stroke.
  ik = InverseKinematics(m, Eigen::Vector3d(0.4, 0, 2.0), I, Vector7d::Zero());
  EXPECT_TRUE(ik.flags & kIkJointLimit);
  EXPECT_NEAR(ik.q[0], m.q_max[0], 1e-9);
  EXPECT_NEAR(ik.p_NE_N.z(), m.l1 / 2, 1e-12);
  // Wrist beyond two turns: stops at the limit instead of unwinding.
  Vector7d hint = Vector7d::Zero();
  hint[4] = 2 * M_PI - 0.01;
  ik = InverseKinematics(m, Eigen::Vector3d(0.4, 0, 0), Yzx(0.1, 0, 0), hint);
  EXPECT_TRUE(ik.flags & kIkJointLimit);
  EXPECT_NEAR(ik.q[4], m.q_max[4], 1e-12);
  // Non-finite input: finite result, flagged.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ik = InverseKinematics(m, Eigen::Vector3d(nan, 0, 0), I, Vector7d::Zero());
  EXPECT_TRUE(ik.q.allFinite());
  EXPECT_TRUE(ik.flags & kIkClamped);
}

TEST(Vishard7, InverseVelocityAtTheStretchedSingularityIsFiniteAndFlagged) {
  const Vishard7Model m;
  Vector7d q = Vector7d::Zero();
  q[5] = M_PI / 2;
  bool singular = false;
  const Vector7d qd = InverseVelocity(m, q, Eigen::Vector3d(0.5, 0.5, 0), Eigen::Vector3d::Zero(), &singular);
  EXPECT_TRUE(qd.allFinite());
  EXPECT_TRUE(singular);
}

TEST(Vishard7, HomeConfigurationPutsTheHandleOnTheOptimalCircleStraightAhead) {
  const Vishard7Model m;
  const Vector7d q = HomeConfiguration(m);
  const Eigen::Isometry3d X = ForwardKinematics(m, q);
  EXPECT_NEAR(X.translation().x(), ComputeManipulabilityOptimum(m).r_opt, 1e-12);
  EXPECT_NEAR(X.translation().y(), 0, 1e-12);
  EXPECT_LT(RotationError(X.linear(), Eigen::Matrix3d::Identity()), 1e-12);
  EXPECT_NEAR(q[5], M_PI / 2, 1e-12);  // wrist in the middle of its yaw range
}

}  // namespace
}  // namespace tp
