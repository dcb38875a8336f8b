// The energy observers and the passivity controllers of common/tdpa against analytic energies.
#include "common/tdpa/tdpa.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace tp::tdpa {
namespace {

Axes Uniform(double e) { return Axes::Constant(e); }

// A far side that has put `e` into the channel on every axis since we listened.
PeerEnergy PeerWith(double e) {
  PeerEnergy p;
  const Axes zero = Axes::Zero(), some = Uniform(e);
  p.Receive(0, zero.data());
  p.Receive(1, some.data());
  return p;
}

TEST(PeerEnergy, FirstMessageOnlySetsTheBaseline) {
  PeerEnergy p;
  const Axes e = Uniform(5.0);
  EXPECT_TRUE(p.Receive(10, e.data()));
  EXPECT_EQ(p.energy(), Axes::Zero());
  const Axes e2 = Uniform(7.0);
  EXPECT_TRUE(p.Receive(11, e2.data()));
  EXPECT_DOUBLE_EQ(p.energy()[0], 2.0);
}

TEST(PeerEnergy, LostMessagesOnlyDelayTheSum) {
  PeerEnergy a, b;
  for (int seq = 0; seq <= 100; ++seq) {
    const Axes e = Uniform(0.01 * seq);
    a.Receive(seq, e.data());
    if (seq % 3 == 0 || seq == 100) b.Receive(seq, e.data());  // two of three lost
  }
  EXPECT_NEAR(a.energy()[3], 1.0, 1e-12);
  EXPECT_NEAR(b.energy()[3], 1.0, 1e-12);
}

TEST(PeerEnergy, OlderSeqNeverDecreasesOrAddsAnything) {
  PeerEnergy p;
  const Axes e0 = Uniform(0), e5 = Uniform(5), e3 = Uniform(3), e9 = Uniform(9);
  p.Receive(0, e0.data());
  p.Receive(5, e5.data());
  EXPECT_FALSE(p.Receive(3, e3.data()));  // reordered: arrives after seq 5
  EXPECT_FALSE(p.Receive(5, e9.data()));  // the same seq again, whatever it claims: not counted
  EXPECT_DOUBLE_EQ(p.energy()[0], 5.0);
  EXPECT_EQ(p.ignored(), 1);
}

TEST(PeerEnergy, RejectsASumThatGoesDownOrIsNotFinite) {
  PeerEnergy p;
  const Axes e5 = Uniform(5), e4 = Uniform(4);
  Axes bad = Uniform(6);
  bad[2] = NAN;
  p.Receive(0, e5.data());
  EXPECT_FALSE(p.Receive(1, e4.data()));
  EXPECT_FALSE(p.Receive(2, bad.data()));
  bad[2] = -1;
  EXPECT_FALSE(p.Receive(3, bad.data()));
  EXPECT_EQ(p.energy(), Axes::Zero());
}

TEST(PeerEnergy, ARestartOfTheFarSideStartsANewBaseline) {
  PeerEnergy p;
  const Axes a = Uniform(0), b = Uniform(50), c = Uniform(1), d = Uniform(3);
  p.Receive(0, a.data());
  p.Receive(5000, b.data());
  EXPECT_TRUE(p.Receive(0, c.data()));  // seq back by more than kRestartSeqGap
  EXPECT_EQ(p.restarts(), 1);
  EXPECT_DOUBLE_EQ(p.energy()[0], 50.0);
  p.Receive(1, d.data());
  EXPECT_DOUBLE_EQ(p.energy()[0], 52.0);
}

// A damper f = -b v on x = A sin(w t): over one period the handle puts pi b w A^2 into the channel
// (its work against the rendered force), and a spring f = -k x takes in k A^2 and gives back k A^2.
TEST(Observer, MatchesTheAnalyticEnergyOfADamperAndASpring) {
  const double A = 0.02, w = 2 * M_PI * 2.0, b = 30.0, k = 800.0, dt = 1e-4;
  const int n = static_cast<int>(std::round(2 * M_PI / w / dt));
  const PeerEnergy rich = PeerWith(1e6);  // far more than this needs: no controller action
  Ledger ledger;
  for (int s = 1; s <= n; ++s) {
    const double x0 = A * std::sin(w * (s - 1) * dt), x1 = A * std::sin(w * s * dt);
    const double xm = 0.5 * (x0 + x1), v = (x1 - x0) / dt;
    Axes dx = Axes::Zero(), f = Axes::Zero();
    dx[0] = dx[4] = x1 - x0;
    f[0] = -b * v;  // translation x: damper
    f[4] = -k * xm; // rotation y: spring (same units per radian)
    EXPECT_EQ(ImpedanceStep(rich, dx, &f, &ledger), 0u);
  }
  EXPECT_NEAR(ledger.in[0] - ledger.out[0], M_PI * b * w * A * A, 1e-3 * M_PI * b * w * A * A);
  EXPECT_NEAR(ledger.out[0], 0.0, 1e-12);
  EXPECT_NEAR(ledger.in[4], k * A * A, 1e-3 * k * A * A);
  EXPECT_NEAR(ledger.out[4], k * A * A, 1e-3 * k * A * A);
  EXPECT_EQ(ledger.dissipated, Axes::Zero());
}

TEST(ImpedanceStep, ScalesTheForceDownToTheBudgetAndNeverReversesIt) {
  const PeerEnergy p = PeerWith(0.3);
  Ledger ledger;
  Axes dx = Uniform(0.01), f = Uniform(50.0);  // would deliver 0.5 J per axis
  f[1] = -50.0;                                // axis 1 takes energy in: untouched
  const uint32_t acted = ImpedanceStep(p, dx, &f, &ledger);
  EXPECT_EQ(acted, 0b111101u);
  EXPECT_NEAR(f[0], 30.0, 1e-12);
  EXPECT_DOUBLE_EQ(f[1], -50.0);
  EXPECT_NEAR(ledger.out[0], 0.3, 1e-12);
  EXPECT_NEAR(ledger.dissipated[0], 0.2, 1e-12);
  EXPECT_NEAR(ledger.in[1], 0.5, 1e-12);
  EXPECT_NEAR(Observed(p, ledger)[0], 0.0, 1e-12);
  // Budget spent: the next output-producing force on that axis is removed entirely.
  ImpedanceStep(p, dx, &f, &ledger);
  EXPECT_DOUBLE_EQ(f[0], 0.0);
}

TEST(AdmittanceStep, ShortensTheCommandedMotionAndCountsTheDrift) {
  const PeerEnergy p = PeerWith(0.1);
  Ledger ledger;
  DriftConfig dc;
  dc.max_rate_mps = dc.max_rate_radps = 0;  // no drift compensation here
  Axes f = Uniform(20.0), dx = Uniform(0.01), drift = Axes::Zero();  // wants 0.2 J per axis
  EXPECT_EQ(AdmittanceStep(p, dc, 1e-3, f, &dx, &drift, &ledger), 0b111111u);
  EXPECT_NEAR(dx[0], 0.005, 1e-12);
  EXPECT_NEAR(drift[0], -0.005, 1e-12);
  EXPECT_NEAR(ledger.out[0], 0.1, 1e-12);
  EXPECT_NEAR(ledger.dissipated[0], 0.1, 1e-12);
}

TEST(AdmittanceStep, DriftReturnsFreelyWithoutForceAndOnlyWithBudgetAgainstIt) {
  const PeerEnergy p = PeerWith(0.0);
  Ledger ledger;
  DriftConfig dc;
  Axes drift = Uniform(-0.01), f = Axes::Zero();
  f[2] = 10.0;  // axis 2: returning the drift (+dx) would push against f with no budget
  for (int k = 0; k < 5000; ++k) {
    Axes dx = Axes::Zero();
    AdmittanceStep(p, dc, 1e-3, f, &dx, &drift, &ledger);
  }
  EXPECT_NEAR(drift[0], 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(drift[2], -0.01);
  EXPECT_EQ(ledger.out, Axes::Zero());
}

}  // namespace
}  // namespace tp::tdpa
