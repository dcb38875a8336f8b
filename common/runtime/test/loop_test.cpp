#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"

namespace tp {
namespace {

TEST(Percentile, MatchesSortedOrderStatistics) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  std::vector<double> scratch(v.size());
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 0.5, scratch.data()), 50);
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 0.99, scratch.data()), 99);
  EXPECT_DOUBLE_EQ(Percentile(v.data(), v.size(), 1.0, scratch.data()), 100);
}

TEST(PeriodicLoop, RunsAtTheConfiguredPeriodOnAverage) {
  PeriodicLoop loop({.period_s = 0.002});
  double first = 0, last = 0;
  loop.Run([&](const LoopTick& t) {
    if (t.cycle == 0) first = t.now_s;
    last = t.now_s;
    return t.cycle < 200;
  });
  // Absolute deadlines: a cycle never starts before its deadline. (How late it starts is a
  // benchmark question: see bench/loop; this machine is shared and noisy.)
  EXPECT_GE(last - first, 200 * 0.002 - 1e-4);
  EXPECT_EQ(loop.Stats().cycles, 200);
}

TEST(PeriodicLoop, CountsOverrunsAndFaultsAfterTooManyInARow) {
  PeriodicLoop loop({.period_s = 0.001, .max_consecutive_overruns = 3});
  bool recovered = false;  // a cycle after the stalls found no overrun in a row
  loop.Run([&](const LoopTick& t) {
    if (t.cycle >= 5 && t.cycle < 10) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    // On a loaded machine any cycle may be late: recovery is the run of overruns ending at all.
    if (t.cycle >= 20) recovered = loop.Stats().consecutive_overruns == 0;
    return t.cycle < 20 || (!recovered && t.cycle < 5000);
  });
  const LoopStats s = loop.Stats();
  EXPECT_GE(s.overruns, 5);
  EXPECT_TRUE(s.overrun_fault);
  EXPECT_TRUE(recovered);  // recovered afterwards
  EXPECT_GE(s.compute_max_s, 0.003);
  EXPECT_GE(s.period_max_s, 0.003);
}

TEST(PeriodicLoop, StopsWhenAStopIsRequested) {
  PeriodicLoop loop({.period_s = 0.001});
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    loop.Stop();
  });
  int64_t cycles = 0;
  loop.Run([&](const LoopTick& t) {
    cycles = t.cycle;
    return true;
  });
  stopper.join();
  EXPECT_GT(cycles, 10);
}

TEST(PeriodicLoop, JitterStatisticsReflectTheMeasuredPeriods) {
  PeriodicLoop loop({.period_s = 0.001});
  loop.Run([&](const LoopTick& t) { return t.cycle < 300; });
  const LoopStats s = loop.Stats();
  EXPECT_NEAR(s.period_p50_s, 0.001, 0.0005);
  EXPECT_GE(s.period_p99_s, s.period_p50_s);
  EXPECT_GE(s.period_max_s, s.period_p999_s);
  EXPECT_GE(s.jitter_max_s, s.jitter_p99_s);
}

TEST(LoopTrigger, ANotificationBeforeTheWaitIsNotLostAndTheDeadlineEndsAnEmptyWait) {
  LoopTrigger trigger;
  EXPECT_FALSE(trigger.WaitUntil(MonotonicSeconds() - 1.0));  // nothing pending, deadline passed
  trigger.Notify();
  EXPECT_TRUE(trigger.WaitUntil(MonotonicSeconds() + 60.0));  // pending: returns at once
  EXPECT_FALSE(trigger.WaitUntil(MonotonicSeconds() + 0.01)); // consumed by the previous wait
}

// RecentStats() is Stats() computed at the first call and then once per 1/20 s worth of cycles
// (50 at 1 kHz): the cycles it reports step 0, 50, 100 while the loop counts on.
TEST(PeriodicLoop, RecentStatsAreRefreshedEveryTwentiethOfASecondOfCycles) {
  PeriodicLoop loop({.period_s = 0.001, .max_consecutive_overruns = 1 << 30});
  std::vector<int64_t> reported;
  loop.Run([&](const LoopTick& t) {
    reported.push_back(loop.RecentStats().cycles);
    return t.cycle < 119;
  });
  ASSERT_EQ(reported.size(), 120u);
  for (size_t k = 0; k < reported.size(); ++k) EXPECT_EQ(reported[k], static_cast<int64_t>(k / 50 * 50)) << k;
}

// With a pump bus the waiting thread dispatches the bus itself: a message whose handler notifies
// ends the wait, every other subscription is dispatched on the same thread, and with no input the
// wait ends at its deadline (up to the bus' 1 ms rounding later), not never.
TEST(LoopTrigger, APumpDispatchesTheBusOnTheWaitingThread) {
  MemoryBus bus;
  LoopTrigger trigger(&bus);
  std::thread::id input_thread, other_thread;
  int others = 0;
  bus.Subscribe("OTHER", [&](const std::string&, const void*, int, double) {
    other_thread = std::this_thread::get_id();
    ++others;
  });
  bus.Subscribe("INPUT", [&](const std::string&, const void*, int, double) {
    input_thread = std::this_thread::get_id();
    trigger.Notify();
  });
  const char byte = 1;
  std::thread publisher([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    bus.Publish("OTHER", &byte, 1);
    bus.Publish("INPUT", &byte, 1);
  });
  EXPECT_TRUE(trigger.WaitUntil(MonotonicSeconds() + 5.0));
  publisher.join();
  EXPECT_EQ(input_thread, std::this_thread::get_id());
  EXPECT_EQ(other_thread, std::this_thread::get_id());
  EXPECT_EQ(others, 1);

  bus.Publish("OTHER", &byte, 1);  // not an input: dispatched, but the wait goes on to its deadline
  const double deadline = MonotonicSeconds() + 0.02;
  EXPECT_FALSE(trigger.WaitUntil(deadline));
  EXPECT_GE(MonotonicSeconds(), deadline);
  EXPECT_EQ(others, 2);
}

// An input-clocked loop with a pump runs one cycle per input with no other thread dispatching.
TEST(PeriodicLoop, AnInputClockedLoopWithAPumpNeedsNoBusThread) {
  MemoryBus bus;
  LoopTrigger trigger(&bus);
  bus.Subscribe("INPUT", [&](const std::string&, const void*, int, double) { trigger.Notify(); });
  PeriodicLoop loop({.period_s = 1.0, .trigger = &trigger});
  std::atomic<int> cycles{0};
  std::thread inputs([&] {
    const char byte = 1;
    for (int i = 1; i <= 3; ++i) {
      while (cycles.load() < i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(150));  // past the period / 8 gap
      bus.Publish("INPUT", &byte, 1);
    }
  });
  std::vector<double> dts;
  loop.Run([&](const LoopTick& t) {
    if (t.cycle > 0) dts.push_back(t.dt_s);
    return ++cycles < 4;
  });
  inputs.join();
  EXPECT_EQ(cycles.load(), 4);  // the first cycle, then one per input
  // Each woken by its input ~0.15 s after the previous cycle, none by the 2 s watchdog.
  ASSERT_EQ(dts.size(), 3u);
  for (double dt : dts) EXPECT_LT(dt, 1.0);
}

// A timer loop with a dispatch bus delivers the messages queued since the last cycle on its own
// thread, before the body runs: a body sees what was published before its cycle started.
TEST(PeriodicLoop, ATimerLoopWithDispatchDeliversTheBusBeforeEachCycle) {
  MemoryBus bus;
  std::vector<int> seen;  // the value of each message, appended on dispatch
  std::thread::id handler_thread;
  bus.Subscribe("IN", [&](const std::string&, const void* data, int, double) {
    handler_thread = std::this_thread::get_id();
    seen.push_back(*static_cast<const char*>(data));
  });
  PeriodicLoop loop({.period_s = 0.002, .dispatch = &bus});
  std::vector<size_t> seen_at_cycle;
  loop.Run([&](const LoopTick& t) {
    seen_at_cycle.push_back(seen.size());
    const char value = static_cast<char>(t.cycle);
    bus.Publish("IN", &value, 1);  // delivered before the next cycle's body
    return t.cycle < 4;
  });
  ASSERT_EQ(seen_at_cycle.size(), 5u);
  for (size_t k = 0; k < seen_at_cycle.size(); ++k) EXPECT_EQ(seen_at_cycle[k], k);
  EXPECT_EQ(handler_thread, std::this_thread::get_id());
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3}));
}

// Input-clocked: one cycle per input, not per timer slot. The period (1 s) is so long that the
// 2-period timeout never fires while the inputs come every ~0.15 s.
TEST(PeriodicLoop, AnInputClockedLoopRunsOneCyclePerInput) {
  LoopTrigger trigger;
  PeriodicLoop loop({.period_s = 1.0, .trigger = &trigger});
  std::atomic<int> cycles{0};
  std::thread inputs([&] {
    for (int i = 1; i <= 5; ++i) {
      while (cycles.load() < i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(150));  // past the period / 8 gap
      trigger.Notify();
    }
    while (cycles.load() < 6) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    loop.Stop();
    trigger.Notify();
  });
  loop.Run([&](const LoopTick&) {
    ++cycles;
    return true;
  });
  inputs.join();
  EXPECT_EQ(cycles.load(), 6);  // the first cycle, then one per input
  EXPECT_EQ(loop.Stats().overruns, 0);
}

// A flood of inputs cannot spin the loop: cycles stay at least period / 8 apart.
TEST(PeriodicLoop, AFloodOfInputsIsRateLimited) {
  LoopTrigger trigger;
  PeriodicLoop loop({.period_s = 0.8, .trigger = &trigger});
  std::vector<double> starts;
  std::atomic<bool> done{false};
  std::thread flood([&] {
    const double end = MonotonicSeconds() + 0.5;
    while (MonotonicSeconds() < end) trigger.Notify();
    loop.Stop();
    done = true;
  });
  loop.Run([&](const LoopTick& t) {
    starts.push_back(t.now_s);
    return !done.load();
  });
  flood.join();
  ASSERT_GE(starts.size(), 2u);
  for (size_t i = 1; i < starts.size(); ++i) EXPECT_GE(starts[i] - starts[i - 1], 0.1 - 1e-4);
}

// Simulated wall clock: the steps owed follow floor((now - start) / dt) + 1 exactly; a stall owes
// more than the cap, the excess is given up once and the clock goes on from there.
TEST(FixedStepClock, OwesTheElapsedStepsAtMostTheCapAndGivesUpTheRest) {
  FixedStepClock c(10.0, 0.001, 2);
  EXPECT_EQ(c.Take(10.0), 1);        // the first step at start
  EXPECT_EQ(c.Take(10.00099), 0);    // woke a little early
  EXPECT_EQ(c.Take(10.0011), 1);
  EXPECT_EQ(c.Take(10.0031), 2);     // one cycle late: caught up
  EXPECT_EQ(c.behind(), 0);
  EXPECT_EQ(c.Take(10.0101), 2);     // stalled 7 ms: 7 owed, 2 taken, 5 given up
  EXPECT_EQ(c.behind(), 5);
  EXPECT_EQ(c.Take(10.0111), 1);     // on time again from there
  EXPECT_EQ(c.Take(10.0121), 1);
  EXPECT_EQ(c.behind(), 5);
}

// With a backlog the steps owed beyond the cap stay owed (up to the backlog) and are taken over
// the next cycles, the cap at a time; only the rest is given up. Over a stall within the backlog
// the steps taken add up to the wall clock's exactly.
TEST(FixedStepClock, KeepsABacklogOfOwedStepsAndCatchesItUpOverTheNextCycles) {
  FixedStepClock c(10.0, 0.001, 2, 4);
  EXPECT_EQ(c.Take(10.0), 1);
  EXPECT_EQ(c.Take(10.0051), 2);  // stalled: 5 owed, 2 taken, 3 kept
  EXPECT_EQ(c.owed(), 3);
  EXPECT_EQ(c.Take(10.0052), 2);
  EXPECT_EQ(c.Take(10.0053), 1);
  EXPECT_EQ(c.owed(), 0);
  EXPECT_EQ(c.behind(), 0);       // 1 + 2 + 2 + 1 = 6 steps: those of 10.000 ... 10.005
  EXPECT_EQ(c.Take(10.0161), 2);  // stalled 10.8 ms: 11 owed, 2 taken, 4 kept, 5 given up
  EXPECT_EQ(c.behind(), 5);
  EXPECT_EQ(c.owed(), 4);
  EXPECT_EQ(c.Take(10.0162), 2);
  EXPECT_EQ(c.Take(10.0163), 2);
  EXPECT_EQ(c.Take(10.0164), 0);  // caught up to the clock moved on by the 5 given up
  EXPECT_EQ(c.Take(10.0171), 1);
  EXPECT_EQ(c.behind(), 5);
}

// A clock started by its loop counts from the first tick's slot, not from when that tick woke: the
// same steps as a clock constructed with the slot as its start.
TEST(FixedStepClock, StartedByTheFirstTickCountsFromItsSlot) {
  FixedStepClock by_tick(0.001, 2), by_start(10.0, 0.001, 2);
  const double wakes[] = {10.0004, 10.0011, 10.00195, 10.0031, 10.0101, 10.0111};
  for (const double now : wakes) {
    LoopTick tick;
    tick.now_s = now;
    tick.scheduled_s = 10.0 + std::floor((now - 10.0) / 0.001) * 0.001;
    EXPECT_EQ(by_tick.Take(tick), by_start.Take(now)) << now;
  }
  EXPECT_EQ(by_tick.behind(), by_start.behind());
  EXPECT_EQ(by_tick.behind(), 5);
}

// The slot arithmetic against integer truth: with period 2 ms and phase 0.3 ms the slots are the
// times 2k + 0.3 ms; the next one at or after now, not more than a period later.
TEST(NextPhaseSlot, IsTheFirstWholePeriodPlusThePhaseAtOrAfterNow) {
  EXPECT_NEAR(NextPhaseSlot(100.0, 0.002, 0.0003), 100.0003, 1e-12);
  EXPECT_NEAR(NextPhaseSlot(100.0004, 0.002, 0.0003), 100.0023, 1e-12);
  EXPECT_NEAR(NextPhaseSlot(100.0003, 0.002, 0.0003), 100.0003, 1e-12);  // on a slot: that slot
  EXPECT_NEAR(NextPhaseSlot(12345.6789, 0.001, 0.0), 12345.679, 1e-9);
  for (double now = 5000.0; now < 5000.01; now += 0.000137) {
    const double slot = NextPhaseSlot(now, 0.001, 0.0004);
    EXPECT_GE(slot, now);
    EXPECT_LT(slot - now, 0.001 + 1e-12);
    const double k = (slot - 0.0004) / 0.001;
    EXPECT_NEAR(k, std::round(k), 1e-6) << now;
  }
}

// A timer loop with a phase has every slot at a whole period plus the phase on the monotonic clock
// (that is what keeps two processes at a fixed phase), wakes at or after it, and keeps the grid
// after an overrun (it skips slots, it does not shift them). Without a phase, the slots count from
// the start.
TEST(PeriodicLoop, APhaseFixesTheSlotsToWholePeriodsOfTheMonotonicClock) {
  const double period = 0.002, phase = 0.0007;
  PeriodicLoop loop({.period_s = period, .max_consecutive_overruns = 1 << 30, .phase_s = phase});
  std::vector<LoopTick> ticks;
  loop.Run([&](const LoopTick& t) {
    ticks.push_back(t);
    if (t.cycle == 5) std::this_thread::sleep_for(std::chrono::microseconds(4500));  // an overrun
    return t.cycle < 19;
  });
  ASSERT_EQ(ticks.size(), 20u);
  // Rounding allowance: a few ulp of the monotonic time (it grows with the machine's uptime).
  const double ulp = std::nextafter(ticks[0].scheduled_s, 1e300) - ticks[0].scheduled_s;
  for (const LoopTick& t : ticks) {
    const double k = (t.scheduled_s - phase) / period;
    EXPECT_NEAR(k, std::round(k), 16 * ulp / period) << t.cycle;
    EXPECT_GE(t.now_s, t.scheduled_s) << t.cycle;
  }
  EXPECT_GE(ticks[6].scheduled_s - ticks[5].scheduled_s, 3 * period - 1e-9);  // slots skipped
  // Each slot is the first one plus a whole number of periods to a few ulp (20 cycles are too few
  // to tell a running sum's drift from this; the formula in Run is what keeps it from growing).
  for (const LoopTick& t : ticks) {
    const double k = (t.scheduled_s - ticks[0].scheduled_s) / period;
    EXPECT_NEAR(k, std::round(k), 4 * ulp / period) << t.cycle;
  }
  EXPECT_GE(loop.Stats().overruns, 1);

  PeriodicLoop unphased({.period_s = period});
  const double before = MonotonicSeconds();
  LoopTick first;
  unphased.Run([&](const LoopTick& t) {
    first = t;
    return false;
  });
  EXPECT_GE(first.scheduled_s, before);  // the first slot is the start itself
  EXPECT_LE(first.scheduled_s, first.now_s);
}

}  // namespace
}  // namespace tp
