#include <gtest/gtest.h>

#include "common/runtime/node.hpp"

namespace tp {
namespace {

TEST(HeartbeatPublisher, PublishesAtItsRateWithTheLoopStatistics) {
  MemoryBus bus;
  Subscriber<heartbeat_t> sub(bus, channels::kHeartbeat, {}, Publishers::kMany);
  HeartbeatPublisher hb(bus, "proc", 10.0);
  LoopStats s;
  s.cycles = 42;
  s.overruns = 3;
  RxCounters rx;
  rx.rejected = 7;
  for (int i = 0; i < 100; ++i) hb.Update(i * 0.01, heartbeat_t::RUNNING, "", s, rx, 2, 5);
  bus.HandleAll();
  EXPECT_EQ(sub.counters().accepted, 10);  // 1 s at 10 Hz
  const auto m = sub.Latest()->msg;
  EXPECT_EQ(m.process, "proc");
  EXPECT_EQ(m.cycles, 42);
  EXPECT_EQ(m.overruns, 3);
  EXPECT_EQ(m.rx_rejected, 7);
  EXPECT_EQ(m.rx_stale_events, 2);
  EXPECT_EQ(m.flags, 5);
}

TEST(StaleWatch, CountsTransitionsIntoStaleness) {
  StaleWatch w(0.02, "IN");
  EXPECT_TRUE(w.Update(0.0, 0.001));
  EXPECT_FALSE(w.Update(0.001, 0.05));
  EXPECT_FALSE(w.Update(0.002, 0.06));
  EXPECT_TRUE(w.Update(0.003, 0.0));
  EXPECT_FALSE(w.Update(0.004, 1.0));
  EXPECT_EQ(w.stale_events(), 2);
}

// The record of the last transition: the cycle that found the input stale, the one before, and
// the receive time of the last message (now - age), on the caller's clock; published in the
// heartbeat of the process that reports the watch.
TEST(StaleWatch, RecordsItsLastTransitionAndTheHeartbeatCarriesIt) {
  MemoryBus bus;
  Subscriber<heartbeat_t> sub(bus, channels::kHeartbeat, {}, Publishers::kMany);
  StaleWatch a(0.0205, "A"), b(0.0505, "B");  // away from the cycle grid
  HeartbeatPublisher hb(bus, "proc", 1000.0);
  hb.Report({&a, &b});
  const double last_rx = 10.0;  // both inputs' last message
  for (int i = 0; i < 100; ++i) {
    const double now = last_rx + 0.001 * i;
    a.Update(now, now - last_rx);
    b.Update(now, now - last_rx);
  }
  EXPECT_DOUBLE_EQ(a.last_transition().detected_s, last_rx + 0.021);
  EXPECT_DOUBLE_EQ(a.last_transition().previous_cycle_s, last_rx + 0.020);
  EXPECT_DOUBLE_EQ(a.last_transition().last_input_s, last_rx);
  hb.Update(20.0, heartbeat_t::SAFE_STOP, "", LoopStats{}, RxCounters{}, 2, 0);
  bus.HandleAll();
  const heartbeat_t m = sub.Latest()->msg;
  EXPECT_EQ(m.stale_input, "B") << "the later of the two transitions";
  EXPECT_EQ(m.stale_max_age_s, 0.0505);
  EXPECT_DOUBLE_EQ(m.stale_last_input_s, last_rx);
  EXPECT_DOUBLE_EQ(m.stale_detected_s, last_rx + 0.051);
  EXPECT_DOUBLE_EQ(m.stale_previous_cycle_s, last_rx + 0.050);
  StaleWatch never(0.02, "C");
  EXPECT_FALSE(never.Update(1.0, INFINITY));
  EXPECT_TRUE(std::isnan(never.last_transition().detected_s)) << "never fresh, so never became stale";
}

}  // namespace
}  // namespace tp
