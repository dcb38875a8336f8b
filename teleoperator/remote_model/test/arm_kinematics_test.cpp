#include <gtest/gtest.h>

#include <random>

#include "teleoperator/remote_model/robot_model.hpp"

namespace tp::remote {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d EulerToR(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Vector3d::UnitY()) * Eigen::AngleAxisd(b, Vector3d::UnitZ()) *
          Eigen::AngleAxisd(c, Vector3d::UnitX()))
      .toRotationMatrix();
}

// A random admissible hand pose in A: reach in the admissible annulus, z within the linear axis,
// |beta| below the wrist bound.
Isometry3d RandomPose(const ArmKinematics& k, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = k.reach_min + (k.reach_max - k.reach_min) * u(rng);
  // The half cylinder in front of the arm (like the ViSHaRD7 workspace, Sec. 3.1): within
  // +-80 deg the elbow-out solution keeps q2 inside +-170 deg.
  const double phi_c = (-80.0 + 160.0 * u(rng)) * M_PI / 180;
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(r * std::cos(phi_c), r * std::sin(phi_c),
                             k.q_min[0] + (k.q_max[0] - k.q_min[0]) * u(rng));
  const double b_max = k.wrist_beta_max - 0.01;
  X.linear() = Eigen::AngleAxisd(k.q4_0, Vector3d::UnitZ()).toRotationMatrix() *
               EulerToR(-M_PI + 2 * M_PI * u(rng), -b_max + 2 * b_max * u(rng),
                        -M_PI + 2 * M_PI * u(rng));
  return X;
}

double PoseError(const Isometry3d& a, const Isometry3d& b) {
  const double dp = (a.translation() - b.translation()).norm();
  const double dr = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return dp + dr;
}

TEST(ArmKinematics, InverseThenForwardIsIdentityOnTenThousandPoses) {
  const RemoteRobotModel model;
  std::mt19937_64 rng(5);
  for (Side s : kSides) {
    const ArmKinematics& k = model.kinematics(s);
    for (int i = 0; i < 10000; ++i) {
      const Isometry3d X = RandomPose(k, rng);
      const ArmIkResult ik = ArmInverseKinematics(k, X, ArmVector::Zero());
      ASSERT_EQ(ik.flags, 0u) << "sample " << i;
      ASSERT_LT(PoseError(ArmForwardKinematics(k, ik.q), X), 1e-9) << "sample " << i;
      // The decoupling of Sec. 4.1.1 holds and joints are within limits.
      EXPECT_NEAR(std::remainder(ik.q[1] + ik.q[2] + ik.q[3] - k.q4_0, 2 * M_PI), 0.0, 1e-12);
      EXPECT_TRUE(((ik.q - k.q_min).array() >= 0).all() && ((k.q_max - ik.q).array() >= 0).all());
      EXPECT_GT(ik.q[2] * k.elbow, 0.0);  // the configured elbow side
    }
  }
}

TEST(ArmKinematics, ForwardThenInverseRecoversTheJointsNearTheHint) {
  const RemoteRobotModel model;
  const ArmKinematics& k = model.kinematics(Side::kLeft);
  const Isometry3d X0 = ArmForwardKinematics(k, model.HomeConfiguration(Side::kLeft));
  std::mt19937_64 rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Isometry3d X = RandomPose(k, rng);
    const ArmVector q = ArmInverseKinematics(k, X, ArmVector::Zero()).q;
    // Shift the 2 pi branches and ask again with the shifted joints as hint: the same branch returns.
    ArmVector q_shift = q;
    for (int j : {3, 4, 6}) {
      const double shifted = q[j] + (q[j] > 0 ? -2 * M_PI : 2 * M_PI);
      if (shifted >= k.q_min[j] && shifted <= k.q_max[j]) q_shift[j] = shifted;
    }
    const ArmVector q2 = ArmInverseKinematics(k, ArmForwardKinematics(k, q_shift), q_shift).q;
    EXPECT_LT((q2 - q_shift).norm(), 1e-9) << "sample " << i;
  }
  EXPECT_LT(PoseError(X0, ArmForwardKinematics(k, ArmInverseKinematics(k, X0, ArmVector::Zero()).q)),
            1e-12);
}

TEST(ArmKinematics, GeometricJacobianMatchesFiniteDifferences) {
  const RemoteRobotModel model;
  const ArmKinematics& k = model.kinematics(Side::kRight);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (int n = 0; n < 500; ++n) {
    ArmVector q;
    for (int i = 0; i < 7; ++i) q[i] = u(rng) * (i == 0 ? 0.3 : 2.5);
    const ArmJacobian J = ArmGeometricJacobian(k, q);
    const Isometry3d X = ArmForwardKinematics(k, q);
    for (int j = 0; j < 7; ++j) {
      ArmVector qp = q;
      qp[j] += h;
      const Isometry3d Xp = ArmForwardKinematics(k, qp);
      const Vector3d v = (Xp.translation() - X.translation()) / h;
      const Eigen::AngleAxisd dR(Xp.linear() * X.linear().transpose());
      const Vector3d w = dR.axis() * dR.angle() / h;
      EXPECT_LT((J.block<3, 1>(0, j) - v).norm(), 1e-5) << "column " << j;
      EXPECT_LT((J.block<3, 1>(3, j) - w).norm(), 1e-5) << "column " << j;
    }
  }
}

TEST(ArmKinematics, JointVelocitiesReproduceTheHandTwistAndTheInverseFunctionsDerivative) {
  const RemoteRobotModel model;
  const ArmKinematics& k = model.kinematics(Side::kLeft);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const Isometry3d X = RandomPose(k, rng);
    const ArmVector q = ArmInverseKinematics(k, X, ArmVector::Zero()).q;
    const Vector3d v(u(rng), u(rng), u(rng)), w(u(rng), u(rng), u(rng));
    bool singular = true;
    const ArmVector qd = ArmJointVelocities(k, q, v, w, &singular);
    if (singular) continue;  // samples close to sin q3 = 0 are checked elsewhere
    Eigen::Matrix<double, 6, 1> twist;
    twist << v, w;
    EXPECT_LT((ArmGeometricJacobian(k, q) * qd - twist).norm(), 1e-9);
    EXPECT_NEAR(qd[1] + qd[2] + qd[3], 0.0, 1e-12);  // keeps the decoupling
    // Derivative of the inverse function along the twist (central difference).
    const double h = 1e-6;
    auto moved = [&](double t) {
      Isometry3d Y = X;
      Y.translation() += v * t;
      Y.linear() = Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix() * X.linear();
      return ArmInverseKinematics(k, Y, q).q;
    };
    const ArmVector qd_fd = (moved(h) - moved(-h)) / (2 * h);
    EXPECT_LT((qd_fd - qd).norm(), 1e-4 * (1 + qd.norm()));
  }
}

TEST(ArmKinematics, UnreachableTargetsAreClampedAndFlaggedWithoutNaN) {
  const RemoteRobotModel model;
  const ArmKinematics& k = model.kinematics(Side::kLeft);
  const ArmVector home = model.HomeConfiguration(Side::kLeft);
  Isometry3d X = Isometry3d::Identity();

  X.translation() = Vector3d(2.0, 0.0, 0.0);  // too far: radially clamped to reach_max
  ArmIkResult ik = ArmInverseKinematics(k, X, home);
  EXPECT_TRUE(ik.flags & kArmIkReachClamped);
  EXPECT_NEAR(ArmForwardKinematics(k, ik.q).translation().x(), k.reach_max, 1e-12);

  X.translation() = Vector3d(0.0, 0.0, 0.0);  // on the singular axis x = y = 0
  ik = ArmInverseKinematics(k, X, home);
  EXPECT_TRUE(ik.q.allFinite());
  EXPECT_TRUE(ik.flags & kArmIkReachClamped);
  EXPECT_NEAR(ArmForwardKinematics(k, ik.q).translation().head<2>().norm(), k.reach_min, 1e-12);

  X.translation() = Vector3d(0.4, 0.0, 1.0);  // above the linear axis
  ik = ArmInverseKinematics(k, X, home);
  EXPECT_TRUE(ik.flags & kArmIkJointClamped);
  EXPECT_DOUBLE_EQ(ik.q[0], k.q_max[0]);

  X.translation() = Vector3d(0.4, 0.0, 0.0);  // wrist singularity beta = 90 deg
  X.linear() = EulerToR(0.3, M_PI / 2, 0.2);
  ik = ArmInverseKinematics(k, X, home);
  EXPECT_TRUE(ik.flags & kArmIkWristSingular);
  EXPECT_TRUE(ik.q.allFinite());
  EXPECT_NEAR(ik.q[5], k.wrist_beta_max, 1e-12);

  X.translation() = Vector3d(NAN, 0.0, 0.0);
  ik = ArmInverseKinematics(k, X, home);
  EXPECT_EQ(ik.flags, kArmIkBadInput);
  EXPECT_EQ(ik.q, home);
}

TEST(ArmKinematics, ContinuousTargetsGiveContinuousJointsAcrossPlusMinusPi) {
  const RemoteRobotModel model;
  const ArmKinematics& k = model.kinematics(Side::kRight);
  ArmVector q = model.HomeConfiguration(Side::kRight);
  Isometry3d X = ArmForwardKinematics(k, q);
  // R = Ry(t) Rx(1.2 t): the Euler angles are (t, 0, 1.2 t); t passes pi, so a wrapping inverse
  // would jump by 2 pi in q5 and q7.
  for (int i = 0; i <= 4700; ++i) {
    const double t = i * 0.001;
    X.linear() = EulerToR(t, 0.0, 1.2 * t);
    const ArmIkResult ik = ArmInverseKinematics(k, X, q);
    ASSERT_EQ(ik.flags, 0u) << "t = " << t;
    ASSERT_NEAR(ik.q[4], t, 1e-9);
    ASSERT_NEAR(ik.q[6], 1.2 * t, 1e-9);
    q = ik.q;
  }
}

TEST(ArmKinematics, NearestBranchPicksTheRepresentativeClosestToTheHint) {
  EXPECT_NEAR(NearestBranch(0.1, 6.0, -10, 10), 0.1 + 2 * M_PI, 1e-12);
  EXPECT_NEAR(NearestBranch(3.1, -3.1, -4, 4), 3.1 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(NearestBranch(3.1, -3.1, -3.15, 3.15), 3.1, 1e-12);  // only one fits
  EXPECT_DOUBLE_EQ(NearestBranch(3.0, 0.0, -1.0, 1.0), 1.0);        // none fits: nearer bound
}

}  // namespace
}  // namespace tp::remote
