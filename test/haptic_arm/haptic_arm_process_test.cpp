// Multi-process test: tp-haptic-arm against the simulated device (tp-test-arm-sim, the ArmSim
// library tp-master-sim uses) over real LCM (udpm, ttl=0, port 7720).
//
// A constant operator force must move the handle as the admittance model predicts:
// x(t) = F/d (t - tau (1 - exp(-t/tau))), tau = m/d, F = |f| - dead band, over 0.55 s (~80 mm).
// The start time t0 is fitted (one parameter, within 30 ms of the first state that shows the
// force: state messages can be lost or late on a loaded machine); then every sample must lie
// within 1.5 mm + 2 % of the model for the admittance reference and 3 mm + 3 % for the measured
// handle (which adds the joint position loops' lag). The test runs with the shipped config except
// for a 100 ms sensor timeout, so scheduling hiccups of a shared CI machine do not make the arm
// hold in the middle of the measurement (staleness has its own unit tests and is checked at the
// end here by stopping the device).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <mutex>
#include <vector>

#include "common/geometry/geometry.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"
#include "common/testing/process.hpp"
#include "tools/estop/control_socket.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp {
namespace {

using testutil::Child;
using testutil::WaitFor;
using S = haptic_state_t;

constexpr const char* kUrl = "udpm://239.255.76.67:7720?ttl=0";

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

struct Record {
  int64_t utime;
  Eigen::Vector3d ref, pos;
  double f_op_x;
  int32_t flags;
};

class HapticArmProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = Env("TP_BUILD") + "/test";
    config_ = dir + "/haptic_arm_process_test.yaml";
    {
      std::ifstream in(Env("TP_ROOT") + "/config/haptic_arm.yaml");
      std::stringstream text;
      text << in.rdbuf();
      std::string yaml = text.str();
      const std::string key = "sensor_s: 0.02";
      ASSERT_NE(yaml.find(key), std::string::npos);
      yaml.replace(yaml.find(key), key.size(), "sensor_s: 0.1");
      std::ofstream(config_) << yaml;
    }
    bus_ = MakeLcmBus(kUrl);
    states_ = std::make_unique<Subscriber<haptic_state_t>>(*bus_, "HAPTIC_LEFT_STATE");
    states_->OnMessage([this](const Sample<haptic_state_t>& s) {
      const haptic_state_t& m = s.msg;
      std::lock_guard<std::mutex> lock(mutex_);
      records_.push_back({m.utime, Eigen::Vector3d(m.p_WE_ref_W[0], m.p_WE_ref_W[1], m.p_WE_ref_W[2]),
                          Eigen::Vector3d(m.p_WE_W[0], m.p_WE_W[1], m.p_WE_W[2]), m.f_operator_W[0],
                          m.flags});
    });
    hand_ = std::make_unique<Publisher<wrench_t>>(*bus_, "TEST_HAPTIC_LEFT_HAND_WRENCH");
    thread_ = std::make_unique<BusThread>(*bus_);
    sim_ = std::make_unique<Child>(std::vector<std::string>{dir + "/tp-test-arm-sim", "--side", "left",
                                                            "--config", config_, "--lcm-url", kUrl,
                                                            "--platform", "0.5,-0.2,0.3"},
                                   dir + "/haptic_arm_sim.out", dir + "/haptic_arm_sim.err");
    station_ = std::make_unique<Child>(
        std::vector<std::string>{"tp-estop", "station", "--name", "operator", "--released",
                                 "--enable-when-holding", "tp-haptic-arm-left", "--lcm-url", kUrl},
        dir + "/haptic_arm_estop.out", dir + "/haptic_arm_estop.err");
    arm_ = std::make_unique<Child>(std::vector<std::string>{"tp-haptic-arm", "--side", "left", "--config",
                                                            config_, "--lcm-url", kUrl},
                                   dir + "/haptic_arm.out", dir + "/haptic_arm.err");
  }
  void TearDown() override {
    for (Child* c : {arm_.get(), sim_.get(), station_.get()}) {
      c->Signal(SIGTERM);
      c->Wait(5);
    }
    thread_.reset();
  }

  std::vector<Record> Snapshot() {
    std::lock_guard<std::mutex> lock(mutex_);
    return records_;
  }
  size_t Count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return records_.size();
  }
  std::string Latest() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::to_string(records_.size()) + " states, latest flags " +
           (records_.empty() ? "-" : std::to_string(records_.back().flags));
  }
  bool LatestHas(int32_t all, int32_t none) {
    std::lock_guard<std::mutex> lock(mutex_);
    return !records_.empty() && (records_.back().flags & all) == all && (records_.back().flags & none) == 0;
  }
  void Push(const Eigen::Vector3d& f_W) {
    wrench_t w{};
    for (int i = 0; i < 3; ++i) w.force[i] = f_W[i];
    w.valid = true;
    hand_->Publish(w);
  }
  // A command to the e-stop station ("engage why", "release", "enable"); false until it answers.
  static bool Station(const std::string& line) {
    try {
      return estop::SendControl(estop::ControlSocketName("operator", kUrl), line).rfind("ok", 0) == 0;
    } catch (const std::exception&) {
      return false;
    }
  }

  std::string config_;
  std::unique_ptr<Bus> bus_;
  std::unique_ptr<Subscriber<haptic_state_t>> states_;
  std::unique_ptr<Publisher<wrench_t>> hand_;
  std::unique_ptr<BusThread> thread_;
  std::unique_ptr<Child> sim_, station_, arm_;
  std::mutex mutex_;
  std::vector<Record> records_;
};

double StepResponse(double m, double d, double f, double t) {
  const double tau = m / d;
  return f / d * (t - tau * (1 - std::exp(-t / tau)));
}

TEST_F(HapticArmProcess, ConstantOperatorForceMovesTheHandleAsTheAdmittanceModelPredicts) {
  const HapticArmConfig cfg = LoadHapticArmConfig(ConfigNode::LoadFile(config_), "left");
  // Running (tare done) and no stale input.
  ASSERT_TRUE(WaitFor([&] { return LatestHas(0, int32_t{S::FLAG_HOLDING} | S::FLAG_SENSOR_STALE | S::FLAG_PLATFORM_STALE); }, 15))
      << Latest() << "\n" << testutil::ReadFile(Env("TP_BUILD") + "/test/haptic_arm.err");
  const size_t start = Count();

  // 5 N along W's x (the platform is yawed by 0.3 rad, so N is not W), resent at 100 Hz.
  const Eigen::Vector3d f(5.0, 0, 0);
  const double f_eff = f.norm() - cfg.sensor.dead_band_N;
  bool pushed_long_enough = WaitFor([&] {
    Push(f);
    const std::vector<Record> r = Snapshot();
    for (size_t i = start; i < r.size(); ++i) {
      if (r[i].f_op_x > 1.0) return (r.back().utime - r[i].utime) > 600'000;
    }
    return false;
  }, 10);
  ASSERT_TRUE(pushed_long_enough);

  const std::vector<Record> r = Snapshot();
  size_t k0 = start;
  while (r[k0].f_op_x <= 1.0) ++k0;
  const Eigen::Vector3d ref0 = r[k0 - 1].ref, pos0 = r[k0 - 1].pos;
  const double m = cfg.admittance.mass_horizontal_kg, d = cfg.admittance.damping_horizontal_Ns_m;
  auto t_of = [&](size_t i) { return (r[i].utime - r[k0].utime) * 1e-6; };
  size_t k_end = k0;
  while (k_end < r.size() && t_of(k_end) <= 0.55) ++k_end;
  // Fit the start time t0 (one parameter) by least squares.
  double best_t0 = 0, best_sse = INFINITY;
  for (double t0 = -0.002; t0 <= 0.030; t0 += 1e-4) {
    double sse = 0;
    for (size_t i = k0; i < k_end; ++i) {
      const double e = (r[i].ref.x() - ref0.x()) - StepResponse(m, d, f_eff, t_of(i) + t0);
      sse += e * e;
    }
    if (sse < best_sse) {
      best_sse = sse;
      best_t0 = t0;
    }
  }
  RecordProperty("fitted_start_offset_ms", std::to_string(best_t0 * 1e3));
  int checked = 0;
  double worst_ref = 0, worst_pos = 0;
  for (size_t i = k0; i < k_end; ++i) {
    const double t = t_of(i) + best_t0;
    ASSERT_EQ(r[i].flags & (int32_t{S::FLAG_HOLDING} | S::FLAG_SENSOR_STALE), 0) << "at t = " << t;
    const double expect = StepResponse(m, d, f_eff, t);
    const Eigen::Vector3d dref = r[i].ref - ref0, dpos = r[i].pos - pos0;
    EXPECT_NEAR(dref.x(), expect, 1.5e-3 + 0.02 * expect) << "reference at t = " << t;
    EXPECT_LT(dref.tail<2>().norm(), 1.5e-3) << "reference at t = " << t;
    EXPECT_NEAR(dpos.x(), expect, 3e-3 + 0.03 * expect) << "handle at t = " << t;
    worst_ref = std::max(worst_ref, std::abs(dref.x() - expect));
    worst_pos = std::max(worst_pos, std::abs(dpos.x() - expect));
    ++checked;
  }
  std::printf("start offset %.1f ms, worst error: reference %.2f mm, handle %.2f mm over %d states\n",
              best_t0 * 1e3, worst_ref * 1e3, worst_pos * 1e3, checked);
  // Enough of the motion was checked: samples over at least 0.5 s (550 at the nominal 1 kHz; a
  // loaded machine loses or delays some, which is not what this test is about).
  EXPECT_GT(checked, 50);
  EXPECT_GE(t_of(k_end - 1), 0.5);
  EXPECT_GT(StepResponse(m, d, f_eff, 0.5), 0.05);  // the motion is large against the tolerances

  // E-stop: the handle holds although the operator keeps pushing; reset resumes.
  // (Messages are resent until seen: the test must not depend on one UDP datagram.)
  ASSERT_TRUE(Station("engage test"));
  ASSERT_TRUE(WaitFor([&] {
    Push(f);
    return LatestHas(int32_t{S::FLAG_ESTOP} | S::FLAG_HOLDING, 0);
  }, 5));
  size_t held_from = Count();
  ASSERT_TRUE(WaitFor([&] { Push(f); return Count() > held_from + 200; }, 5));  // stopping
  held_from = Count();
  ASSERT_TRUE(WaitFor([&] { Push(f); return Count() > held_from + 300; }, 5));
  {
    const std::vector<Record> h = Snapshot();
    EXPECT_LT((h.back().pos - h[held_from].pos).norm(), 2e-4);
    EXPECT_TRUE(h.back().flags & S::FLAG_ESTOP);
  }
  // A release alone moves nothing (the arm holds, still flagged), then an enable resumes.
  ASSERT_TRUE(Station("release"));
  held_from = Count();
  ASSERT_TRUE(WaitFor([&] { Push(f); return Count() > held_from + 300; }, 5));
  {
    const std::vector<Record> h = Snapshot();
    EXPECT_LT((h.back().pos - h[held_from].pos).norm(), 2e-4);
    EXPECT_TRUE(h.back().flags & S::FLAG_ESTOP);
  }
  ASSERT_TRUE(Station("enable"));
  ASSERT_TRUE(WaitFor([&] { return LatestHas(0, int32_t{S::FLAG_ESTOP} | S::FLAG_HOLDING); }, 5));

  // The device goes silent: the arm flags the stale sensor and holds.
  Push(Eigen::Vector3d::Zero());
  sim_->Signal(SIGTERM);
  EXPECT_TRUE(sim_->Wait(5).has_value());
  EXPECT_TRUE(WaitFor([&] { return LatestHas(int32_t{S::FLAG_SENSOR_STALE} | S::FLAG_HOLDING, 0); }, 5));

  // A clean stop.
  arm_->Signal(SIGTERM);
  const std::optional<int> rc = arm_->Wait(5);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0);
}

TEST(HapticArmProcessCli, HelpVersionAndBadConfig) {
  int rc = -1;
  const std::string dir = Env("TP_BUILD") + "/test";
  const std::string help = testutil::RunAndCapture({"tp-haptic-arm", "--help"}, dir + "/haptic_arm_help.out", 10, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(help.find("--side"), std::string::npos);
  EXPECT_NE(help.find("--config"), std::string::npos);
  const std::string version =
      testutil::RunAndCapture({"tp-haptic-arm", "--version"}, dir + "/haptic_arm_version.out", 10, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(version.find("tp-haptic-arm"), std::string::npos);
  testutil::RunAndCapture({"tp-haptic-arm", "--side", "left", "--config", dir + "/no_such.yaml"},
                         dir + "/haptic_arm_bad.out", 10, &rc);
  EXPECT_EQ(rc, 1);
}

}  // namespace
}  // namespace tp
