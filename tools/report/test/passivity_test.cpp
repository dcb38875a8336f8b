// The passivity figures against values computed by hand: small ledgers here, and the reference
// session's (synthetic_log.hpp) read from a log.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tools/report/passivity.hpp"
#include "tools/report/report.hpp"
#include "tools/report/test/synthetic_log.hpp"

namespace tp::report {
namespace {
namespace fs = std::filesystem;
using testing::Reference;

TEST(CumulativeSteps, CountsARestartedSumFromZero) {
  // 0, 1, 3, then the publisher restarts (1 from zero), then 4: steps 1, 2, 1, 3 = 7.
  EXPECT_EQ(CumulativeSteps({0, 1, 3, 1, 4}), (std::vector<double>{0, 1, 2, 1, 3}));
  EXPECT_TRUE(CumulativeSteps({}).empty());
}

TEST(ComputePassivity, AlignsTheRemoteLedgerByTimeAndHoldsItsLatestValue) {
  // Operator at t = 0, 1, 2, 3; remote at 0.5 and 2.5. Channel energy at each operator sample:
  // t=0: op 0 - 0, no remote yet (0)            ->  0
  // t=1: op 1 - 0, remote (0.5): 0 - 0.5         ->  0.5
  // t=2: op 1 - 3, remote (0.5): -0.5            -> -2.5  (lowest)
  // t=3: op 2 - 3, remote (2.5): 2 - 1           ->  0
  const std::vector<EnergySample> op{{0, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {2, 1, 3, 0.5, 0}, {3, 2, 3, 0.5, 0}};
  const std::vector<EnergySample> rm{{0.5, 0, 0.5, 0, 0.01}, {2.5, 2, 1, 0.2, 0.03}};
  const PassivityFigures p = ComputePassivity(op, rm, 10.0);
  EXPECT_DOUBLE_EQ(p.lowest_channel_energy_J, -2.5);
  EXPECT_DOUBLE_EQ(p.dissipated_operator_J, 0.5);
  EXPECT_DOUBLE_EQ(p.dissipated_remote_J, 0.2);
  EXPECT_DOUBLE_EQ(p.active_fraction_operator, 1.0 / 3.0);  // grew over (1, 2] of [0, 3]
  EXPECT_DOUBLE_EQ(p.active_fraction_remote, 1.0);          // grew over its only interval
  EXPECT_DOUBLE_EQ(p.drift_max_m, 0.03);
  const PassivitySeries s = MakePassivitySeries(op, rm);
  EXPECT_EQ(s.channel_J, (std::vector<double>{0, 0.5, -2.5, 0}));
  EXPECT_EQ(s.operator_observed_J, (std::vector<double>{0, 0, -3, -1}));  // in_remote - out_operator
  EXPECT_EQ(s.remote_observed_J, (std::vector<double>{0 - 0.5, 1 - 1}));  // in_operator - out_remote
  EXPECT_EQ(s.operator_dissipated_J, (std::vector<double>{0, 0, 0.5, 0.5}));
}

TEST(ComputePassivity, WithoutTheRemoteSideOnlyTheOperatorFiguresAreDefined) {
  const PassivityFigures p = ComputePassivity({{0, 0, 0, 0, 0}, {1, 1, 1, 0, 0}}, {}, 10.0);
  EXPECT_DOUBLE_EQ(p.dissipated_operator_J, 0.0);
  EXPECT_DOUBLE_EQ(p.active_fraction_operator, 0.0);
  EXPECT_TRUE(std::isnan(p.lowest_channel_energy_J));
  EXPECT_TRUE(std::isnan(p.dissipated_remote_J));
  EXPECT_TRUE(std::isnan(p.drift_max_m));
}

class PassivityReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tp_passivity_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    testing::WriteReferenceSession((dir_ / "log.lcm").string());
    run_ = ComputeRun(LoadSession((dir_ / "log.lcm").string()), ReportConfig{}, nullptr);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  RunMetrics run_;
};

TEST_F(PassivityReport, TheReferenceLedgersGiveTheHandComputedFigures) {
  const PassivityFigures& left = run_.passivity[kLeft];
  // Dissipated: the last value less the first (0.1 J each side).
  EXPECT_NEAR(left.dissipated_operator_J, 0.1, 1e-9);
  EXPECT_NEAR(left.dissipated_remote_J, 0.1, 1e-9);
  // Lowest channel energy: at the operator sample t = 3 s (its 1 J burst), with the remote sample
  // of 2.983 s (the latest with utime <= 3 s): 0.3 * 3 - (0.1 * 3 + 1) + (0.1 - 0.2) * 2.983.
  const double t_remote = 149 / 50.0 + Reference::kRemoteWrenchPhase_s;
  EXPECT_NEAR(left.lowest_channel_energy_J, 0.9 - 1.3 - 0.1 * t_remote, 1e-9);
  // Operator active: its dissipated energy grows over the 200 intervals of 10 ms ending in (4, 6] s,
  // of the 10 s covered.
  EXPECT_NEAR(left.active_fraction_operator, 2.0 / 10.0, 1e-6);
  // Remote active: it grows over the intervals ending at 2.003 .. 3.003 s (51 of 20 ms) of the
  // 9.98 s from its first sample (0.003 s) to its last (9.983 s).
  EXPECT_NEAR(left.active_fraction_remote, 51 * 0.02 / 9.98, 1e-6);
  EXPECT_NEAR(left.drift_max_m, 0.02, 1e-12);
}

TEST_F(PassivityReport, AControllerThatIsOffGivesZerosNotNulls) {
  const PassivityFigures& right = run_.passivity[kRight];
  EXPECT_EQ(right.dissipated_operator_J, 0.0);
  EXPECT_EQ(right.dissipated_remote_J, 0.0);
  EXPECT_EQ(right.active_fraction_operator, 0.0);
  EXPECT_EQ(right.active_fraction_remote, 0.0);
  EXPECT_EQ(right.drift_max_m, 0.0);
  EXPECT_NEAR(right.lowest_channel_energy_J, 0.0, 1e-12);  // in = out on the operator side
  const Json j = ToJson(run_).at("passivity");
  for (const char* key : {"dissipated_operator_J", "dissipated_remote_J", "lowest_channel_energy_J",
                          "active_fraction_operator", "active_fraction_remote", "drift_max_m"}) {
    EXPECT_TRUE(j.at(key).at("left").is_number()) << key;
    EXPECT_TRUE(j.at(key).at("right").is_number()) << key;
  }
  EXPECT_NEAR(j.at("lowest_channel_energy_J").at("left").get<double>(), run_.passivity[kLeft].lowest_channel_energy_J, 1e-12);
}

}  // namespace
}  // namespace tp::report
