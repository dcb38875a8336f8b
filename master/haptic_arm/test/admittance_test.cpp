#include "master/haptic_arm/admittance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tp {
namespace {

// Analytic mass-damper response to a force step from rest: x(t) = F/d (t - tau (1 - e^(-t/tau))).
double StepResponse(double m, double d, double f, double t) {
  const double tau = m / d;
  return f / d * (t - tau * (1 - std::exp(-t / tau)));
}

TEST(MassDamperStep, MatchesTheAnalyticSolutionOfAForceStep) {
  const double m = 3.0, d = 10.0, f = 4.5, dt = 0.001;
  double v = 0, x = 0;
  for (int k = 1; k <= 2000; ++k) {
    x += MassDamperStep(m, d, f, dt, &v);
    if (k % 250 == 0) {
      const double t = k * dt;
      EXPECT_NEAR(x, StepResponse(m, d, f, t), 1e-12) << t;
      EXPECT_NEAR(v, f / d * (1 - std::exp(-t * d / m)), 1e-12) << t;
    }
  }
}

TEST(MassDamperStep, WithoutDampingIsTheDoubleIntegratorOfEquation1) {
  double v = 0.2, x = 0;
  for (int k = 0; k < 1000; ++k) x += MassDamperStep(2.0, 0.0, 3.0, 0.001, &v);
  EXPECT_NEAR(x, 0.2 * 1.0 + 0.5 * 1.5 * 1.0, 1e-12);
  EXPECT_NEAR(v, 0.2 + 1.5, 1e-12);
}

TEST(MassDamperStep, IsExactForAnyStepLength) {
  // One 0.5 s step equals 500 steps of 1 ms (zero-order hold is exact for constant force).
  double v1 = 0.3, v2 = 0.3;
  const double x1 = MassDamperStep(3.0, 10.0, -2.0, 0.5, &v1);
  double x2 = 0;
  for (int k = 0; k < 500; ++k) x2 += MassDamperStep(3.0, 10.0, -2.0, 0.001, &v2);
  EXPECT_NEAR(x1, x2, 1e-12);
  EXPECT_NEAR(v1, v2, 1e-12);
}

AdmittanceConfig Config() {
  AdmittanceConfig c;
  c.mass_horizontal_kg = 3.0;
  c.mass_vertical_kg = 5.0;
  c.damping_horizontal_Ns_m = 10.0;
  c.damping_vertical_Ns_m = 20.0;
  c.inertia_kgm2 = Eigen::Vector3d(0.01, 0.02, 0.03);
  c.damping_rot_Nms_rad = Eigen::Vector3d(0.05, 0.1, 0.2);
  return c;
}

TEST(Admittance, TranslationFollowsTheMassDamperModelPerDirectionOfW) {
  Admittance a(Config(), Vishard7Model{});
  const Eigen::Vector3d p0(1, 2, 1);
  a.Reset(p0, Eigen::Matrix3d::Identity());
  const Eigen::Vector3d f(2.0, -3.0, 8.0);
  for (int k = 1; k <= 1000; ++k) {
    EXPECT_EQ(a.Step(0.001, f, Eigen::Vector3d::Zero()), 0u);
  }
  EXPECT_NEAR(a.p_W().x() - p0.x(), StepResponse(3, 10, 2.0, 1.0), 1e-12);
  EXPECT_NEAR(a.p_W().y() - p0.y(), StepResponse(3, 10, -3.0, 1.0), 1e-12);
  EXPECT_NEAR(a.p_W().z() - p0.z(), StepResponse(5, 20, 8.0, 1.0), 1e-12);
  EXPECT_TRUE(a.R_WE().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
}

TEST(Admittance, RotationAboutAPrincipalAxisFollowsTheInertiaDamperModel) {
  Admittance a(Config(), Vishard7Model{});
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  a.Reset(Eigen::Vector3d::Zero(), R0);
  const double tau = 0.02;  // about y_E: I = 0.02, D = 0.1
  for (int k = 0; k < 500; ++k) a.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, tau, 0));
  const Eigen::AngleAxisd rel(R0.transpose() * a.R_WE());
  EXPECT_NEAR(rel.angle(), StepResponse(0.02, 0.1, tau, 0.5), 1e-9);
  EXPECT_NEAR(std::abs(rel.axis().y()), 1.0, 1e-9);
  EXPECT_NEAR(a.w_E().y(), tau / 0.1 * (1 - std::exp(-0.5 * 0.1 / 0.02)), 1e-12);
}

TEST(Admittance, TorqueFreeRotationConservesMomentumAndEnergyOfEulersEquations) {
  AdmittanceConfig c = Config();
  c.damping_rot_Nms_rad.setZero();
  Admittance a(c, Vishard7Model{});
  a.Reset(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  const Eigen::Vector3d w0(1.0, 0.3, 2.0);  // within the Table 2 speed limits
  a.SetVelocity(Eigen::Vector3d::Zero(), w0);
  const Eigen::Vector3d I = c.inertia_kgm2;
  const Eigen::Vector3d L0_W = a.R_WE() * I.cwiseProduct(w0);
  const double E0 = 0.5 * w0.dot(I.cwiseProduct(w0));
  for (int k = 0; k < 1000; ++k) a.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d w = a.w_E();
  // The body rate precesses (gyroscopic term) while the angular momentum in W is constant.
  EXPECT_GT((w - w0).norm(), 0.1);
  EXPECT_LT((a.R_WE() * I.cwiseProduct(w) - L0_W).norm() / L0_W.norm(), 0.01);
  EXPECT_NEAR(0.5 * w.dot(I.cwiseProduct(w)), E0, 0.01 * E0);
}

TEST(Admittance, LimitsVelocityAndAccelerationToTable2KeepingTheDirection) {
  const Vishard7Model model;
  Admittance a(Config(), model);
  a.Reset(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  const Eigen::Vector3d f(300, 400, 0);
  Eigen::Vector3d v_prev = a.v_W();
  uint32_t seen = 0;
  for (int k = 0; k < 2000; ++k) {
    seen |= a.Step(0.001, f, Eigen::Vector3d::Zero());
    ASSERT_LE((a.v_W() - v_prev).norm(), model.a_horizontal_max * 0.001 * (1 + 1e-12));
    ASSERT_LE(a.v_W().head<2>().norm(), model.v_horizontal_max * (1 + 1e-12));
    v_prev = a.v_W();
  }
  EXPECT_TRUE(seen & kAdmAccelerationLimit);
  EXPECT_TRUE(seen & kAdmVelocityLimit);
  EXPECT_NEAR(a.v_W().head<2>().norm(), model.v_horizontal_max, 1e-9);
  EXPECT_NEAR(a.v_W().y() / a.v_W().x(), 4.0 / 3.0, 1e-9);
  // Rotation: roll (x_E) up to 8.9 rad/s, pitch/yaw 4.3 rad/s.
  a.Reset(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (int k = 0; k < 3000; ++k) a.Step(0.001, Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 0, 5));
  const Eigen::Vector3d limit(model.w_roll_max, model.w_pitch_yaw_max, model.w_pitch_yaw_max);
  const Eigen::Vector3d ratio = a.w_E().cwiseAbs().cwiseQuotient(limit);
  EXPECT_LE(ratio.maxCoeff(), 1 + 1e-9);
  EXPECT_NEAR(ratio.maxCoeff(), 1.0, 1e-6);  // the torque would drive it far beyond: saturated
}

}  // namespace
}  // namespace tp
