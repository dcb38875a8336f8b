#include <gtest/gtest.h>

#include "common/runtime/node.hpp"

namespace tp {
namespace {

TEST(HeartbeatPublisher, PublishesAtItsRateWithTheLoopStatistics) {
  MemoryBus bus;
  Subscriber<heartbeat_t> sub(bus, channels::kHeartbeat);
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
  StaleWatch w(0.02);
  EXPECT_TRUE(w.Update(0.001));
  EXPECT_FALSE(w.Update(0.05));
  EXPECT_FALSE(w.Update(0.06));
  EXPECT_TRUE(w.Update(0.0));
  EXPECT_FALSE(w.Update(1.0));
  EXPECT_EQ(w.stale_events(), 2);
}

}  // namespace
}  // namespace tp
