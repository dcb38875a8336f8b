#include <gtest/gtest.h>

#include "common/testing/estop_station.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <new>

#include "common/can/wheel_protocol.hpp"
#include "master/platform/platform_node.hpp"

// Counts heap allocations made on this thread while `g_counting` is set.
namespace {
thread_local bool g_counting = false;
thread_local int64_t g_allocations = 0;
}  // namespace
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tp {
namespace {

// A bus that swallows publications and lets the test deliver messages by hand.
class HandBus final : public Bus {
 public:
  bool Publish(const std::string&, const void*, int) override { return true; }
  int Subscribe(const std::string& channel, RawHandler handler) override {
    handlers_.emplace(channel, std::move(handler));
    return next_++;
  }
  void Unsubscribe(int) override {}
  int Handle(int) override { return 0; }
  std::string url() const override { return "hand://"; }
  template <class Msg>
  void Deliver(const std::string& channel, const Msg& m, double t) {
    std::vector<uint8_t> buf(m.getEncodedSize());
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    auto range = handlers_.equal_range(channel);
    for (auto it = range.first; it != range.second; ++it) it->second(channel, buf.data(), static_cast<int>(buf.size()), t);
  }

 private:
  std::multimap<std::string, RawHandler> handlers_;
  int next_ = 1;
};

// Wheel modules that answer every cycle with four healthy status frames.
class EchoCan final : public CanBus {
 public:
  bool Send(const CanFrame& f) override {
    if (f.id == wheelcan::kSyncId) pending_ = true;
    return true;
  }
  int Receive(CanFrame* out, int max) override {
    if (!pending_ || max < 4) return 0;
    pending_ = false;
    for (int i = 0; i < 4; ++i) {
      wheelcan::Status s;
      s.speed = 0.1;
      out[i] = wheelcan::EncodeStatus(i, s);
    }
    return 4;
  }
  CanBusCounters counters() const override { return {}; }
  std::string name() const override { return "echo"; }

 private:
  bool pending_ = true;
};

haptic_state_t Arm(int8_t side) {
  haptic_state_t m{};
  m.side = side;
  const double y = side == haptic_state_t::LEFT ? -1 : 1;
  m.p_PE_P[0] = 0.9;
  m.p_PE_P[1] = 0.25 * y;
  m.p_PN_P[0] = 0.2;
  m.p_PN_P[1] = 0.2 * y;
  m.r_opt = 0.42;
  return m;
}

TEST(PlatformNode, StepDoesNotAllocateOnceRunning) {
  HandBus bus;
  EchoCan can;
  PlatformNodeConfig cfg = LoadPlatformNodeConfig(ConfigNode::LoadString("strategy: arm_workspace"));
  PlatformNode node(bus, can, cfg);
  LoopStats stats;
  double t = 10;
  tracking_operator_t op{};
  op.yaw = M_PI;
  op.p_WSl[0] = op.p_WSr[0] = 1.2;
  tracking_platform_t tr{};
  testutil::EstopStation station = testutil::EstopStation::StackStart();
  for (int k = 0; k < 200; ++k) {  // warm up: every input arrives (in order: seq k), the node runs
    auto in_order = [k](auto m) {
      m.seq = k;
      return m;
    };
    bus.Deliver(channels::kEstop, station.Next(), t);
    bus.Deliver(channels::HapticState("LEFT"), in_order(Arm(haptic_state_t::LEFT)), t);
    bus.Deliver(channels::HapticState("RIGHT"), in_order(Arm(haptic_state_t::RIGHT)), t);
    bus.Deliver(channels::kTrackingOperator, in_order(op), t);
    bus.Deliver(channels::kTrackingPlatform, in_order(tr), t);
    node.Step(t, 0.004, stats);
    t += 0.004;
  }
  ASSERT_EQ(node.heartbeat_state(), +heartbeat_t::RUNNING) << node.status();
  ASSERT_NE(node.state().cmd_vx, 0.0);  // the handles are 0.2 m from the optimum
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 500; ++k) {  // includes heartbeats (10 Hz) and handle-stale cycles
    node.Step(t, 0.004, stats);
    t += 0.004;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
  // The handles and the e-stop station went silent meanwhile.
  EXPECT_EQ(node.heartbeat_state(), +heartbeat_t::ESTOPPED);
}

TEST(Validators, RejectNonFiniteAndOutOfRangeInputs) {
  haptic_state_t h = Arm(haptic_state_t::LEFT);
  EXPECT_EQ(ValidateHapticState(h, haptic_state_t::LEFT), "");
  EXPECT_NE(ValidateHapticState(h, haptic_state_t::RIGHT), "");
  h.r_opt = 0;
  EXPECT_NE(ValidateHapticState(h, haptic_state_t::LEFT), "");
  h = Arm(haptic_state_t::LEFT);
  h.p_PN_P[2] = INFINITY;
  EXPECT_NE(ValidateHapticState(h, haptic_state_t::LEFT), "");
  h = Arm(haptic_state_t::LEFT);
  h.p_PE_P[1] = 7;
  EXPECT_NE(ValidateHapticState(h, haptic_state_t::LEFT), "");
  tracking_operator_t o{};
  EXPECT_EQ(ValidateTrackingOperator(o), "");
  o.p_WSr[1] = NAN;
  EXPECT_NE(ValidateTrackingOperator(o), "");
  o = {};
  o.age_s = -1;
  EXPECT_NE(ValidateTrackingOperator(o), "");
  o = {};
  o.v_WT[0] = INFINITY;  // fed forward to the platform
  EXPECT_NE(ValidateTrackingOperator(o), "");
  tracking_platform_t p{};
  EXPECT_EQ(ValidateTrackingPlatform(p), "");
  p.psi = NAN;
  EXPECT_NE(ValidateTrackingPlatform(p), "");
  p = {};
  p.x = 1e6;
  EXPECT_NE(ValidateTrackingPlatform(p), "");
}

}  // namespace
}  // namespace tp
