#include <arpa/inet.h>
#include <dirent.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/lanes.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/test/raw_sender.hpp"
#include "tp/estop_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp {
namespace {

wrench_t MakeWrench(double fx) {
  wrench_t w{};
  w.force[0] = fx;
  w.valid = true;
  return w;
}

TEST(MemoryBus, RoundTripsTypedMessages) {
  MemoryBus bus;
  Publisher<wrench_t> pub(bus, "W");
  Subscriber<wrench_t> sub(bus, "W");
  auto w = MakeWrench(12.5);
  ASSERT_TRUE(pub.Publish(w));
  EXPECT_EQ(bus.HandleAll(), 1);
  auto s = sub.Latest();
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(s->msg.force[0], 12.5);
  EXPECT_EQ(s->msg.seq, 0);
  EXPECT_GT(s->msg.utime, 0);
}

TEST(MemoryBus, SubscriberKeepsOnlyTheLatestValue) {
  MemoryBus bus;
  Publisher<wrench_t> pub(bus, "W");
  Subscriber<wrench_t> sub(bus, "W");
  for (int i = 0; i < 5; ++i) {
    auto w = MakeWrench(i);
    pub.Publish(w);
  }
  bus.HandleAll();
  EXPECT_DOUBLE_EQ(sub.Latest()->msg.force[0], 4.0);
  EXPECT_EQ(sub.Latest()->msg.seq, 4);
  EXPECT_EQ(sub.counters().accepted, 5);
  EXPECT_EQ(sub.counters().lost, 0);
}

TEST(MemoryBus, AgeGrowsAndIsInfiniteBeforeTheFirstMessage) {
  MemoryBus bus;
  Subscriber<wrench_t> sub(bus, "W");
  EXPECT_TRUE(std::isinf(sub.Age(MonotonicSeconds())));
  Publisher<wrench_t> pub(bus, "W");
  auto w = MakeWrench(1);
  pub.Publish(w);
  bus.HandleAll();
  const double t0 = sub.Latest()->receive_time_s;
  EXPECT_NEAR(sub.Age(t0 + 0.25), 0.25, 1e-12);
  EXPECT_TRUE(sub.Fresh(t0 + 0.01, 0.02));
  EXPECT_FALSE(sub.Fresh(t0 + 0.03, 0.02));
}

TEST(MemoryBus, CountsSeqGapsAsLostMessages) {
  MemoryBus bus;
  Publisher<wrench_t> pub(bus, "W");
  Subscriber<wrench_t> sub(bus, "W");
  for (int64_t seq : {0, 1, 2, 5, 6, 10}) {
    auto w = MakeWrench(1);
    w.seq = seq;
    w.utime = 1;
    pub.PublishAsIs(w);
  }
  bus.HandleAll();
  EXPECT_EQ(sub.counters().lost, 2 + 3);
  EXPECT_EQ(sub.counters().accepted, 6);
}

// Hostile seq values (the extremes of int64) neither overflow (UBSan would say so) nor drive the
// counters negative; the counts are what the gaps are, saturated at INT64_MAX.
TEST(SeqOrder, ExtremeSeqValuesOverflowNothing) {
  RxCounters c;
  SeqOrder s;
  EXPECT_TRUE(s.Take(1, INT64_MIN, 0, &c));
  EXPECT_TRUE(s.Take(1, INT64_MAX, 0, &c));  // a gap of 2^64 - 2: saturates
  EXPECT_EQ(c.lost, INT64_MAX);
  EXPECT_FALSE(s.Take(1, INT64_MIN, 0, &c));
  EXPECT_EQ(c.reordered, 1);
  EXPECT_FALSE(s.Take(1, INT64_MAX, 0, &c));  // not above the last: a replay
  EXPECT_EQ(c.reordered, 2);
  EXPECT_EQ(c.lost, INT64_MAX);
  RxCounters d;
  SeqOrder t;
  for (int64_t seq : {int64_t{5}, int64_t{9}, int64_t{7}, int64_t{10}}) t.Take(1, seq, 0, &d);
  EXPECT_EQ(d.lost, 3 + 0);  // 6, 7, 8 missing after 9; 7 rejected; 9 -> 10 is no gap
  EXPECT_EQ(d.reordered, 1);
}

// A publisher's stream: a captured message replayed is rejected, a restarted publisher (a newer
// instance, seq from 0) is taken at once, and its predecessor's late messages are rejected while
// the new one is heard; an older instance takes over only after kInstanceTakeoverS of silence.
TEST(SeqOrder, RejectsReplaysAndAcceptsARestartedPublisher) {
  RxCounters c;
  SeqOrder s;
  EXPECT_TRUE(s.Take(100, 0, 0.0, &c));
  EXPECT_TRUE(s.Take(100, 1, 0.001, &c));
  EXPECT_FALSE(s.Take(100, 1, 0.002, &c)) << "a replay of the last message";
  EXPECT_FALSE(s.Take(100, 0, 0.003, &c)) << "a replay of an older message";
  EXPECT_TRUE(s.Take(200, 0, 0.5, &c)) << "the publisher restarted";
  EXPECT_EQ(c.restarts, 1);
  EXPECT_FALSE(s.Take(100, 2, 0.6, &c)) << "the old instance, while the new one is heard";
  EXPECT_TRUE(s.Take(200, 1, 0.7, &c));
  EXPECT_FALSE(s.Take(50, 9, 0.7 + kInstanceTakeoverS - 0.01, &c));
  EXPECT_TRUE(s.Take(50, 9, 0.7 + kInstanceTakeoverS + 0.01, &c)) << "the newer instance went silent";
  EXPECT_EQ(c.restarts, 2);
  EXPECT_EQ(c.reordered, 4);
  EXPECT_EQ(c.lost, 0);
}

// Several publishers on one channel (heartbeats): each instance is ordered on its own, none
// shuts another out, and more instances than slots forget the least recently heard.
TEST(SeqOrderMany, OrdersEachPublisherOnItsOwn) {
  RxCounters c;
  SeqOrderMany m;
  for (int64_t seq = 0; seq < 3; ++seq)
    for (int64_t inst : {300, 100, 200}) EXPECT_TRUE(m.Take(inst, seq, 0.01 * seq, &c));
  EXPECT_FALSE(m.Take(100, 1, 0.1, &c));
  EXPECT_FALSE(m.Take(300, 2, 0.1, &c));
  EXPECT_EQ(c.reordered, 2);
  EXPECT_EQ(c.lost, 0);
  for (int64_t inst = 1000; inst < 1000 + SeqOrderMany::kStreams; ++inst) EXPECT_TRUE(m.Take(inst, 0, 1.0, &c));
  EXPECT_TRUE(m.Take(100, 1, 1.1, &c)) << "forgotten: starts again";
}

// Through the typed subscriber: a replayed message does not replace the latest and is counted
// as rejected; a publisher made later (a restart) is taken.
TEST(Subscriber, RejectsAReplayedMessageAndTakesARestartedPublisher) {
  MemoryBus bus;
  Subscriber<wrench_t> sub(bus, "W");
  wrench_t captured{};
  {
    Publisher<wrench_t> pub(bus, "W");
    for (int i = 0; i < 3; ++i) {
      wrench_t w{};
      w.force[0] = i;
      pub.Publish(w);
      if (i == 1) captured = w;
    }
    bus.HandleAll();
    pub.PublishAsIs(captured);
    bus.HandleAll();
    EXPECT_EQ(sub.Latest()->msg.force[0], 2.0);
    EXPECT_EQ(sub.counters().rejected, 1);
    EXPECT_EQ(sub.last_reject_reason(), kOutOfOrder);
  }
  Publisher<wrench_t> restarted(bus, "W");
  EXPECT_GT(restarted.instance(), captured.instance);
  wrench_t w{};
  w.force[0] = 7;
  restarted.Publish(w);
  bus.HandleAll();
  EXPECT_EQ(sub.Latest()->msg.force[0], 7.0);
  EXPECT_EQ(sub.counters().restarts, 1);
}

TEST(MemoryBus, RejectsUndecodableAndInvalidMessages) {
  MemoryBus bus;
  Subscriber<wrench_t> sub(bus, "W", [](const wrench_t& w) -> std::string {
    return AllFinite(w.force) ? "" : "non-finite force";
  });
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  bus.Publish("W", junk, sizeof(junk));
  Publisher<wrench_t> pub(bus, "W");
  auto bad = MakeWrench(NAN);
  pub.Publish(bad);
  // A message of a different type on the channel fails the fingerprint check.
  Publisher<estop_t> other(bus, "W");
  estop_t e{};
  other.Publish(e);
  bus.HandleAll();
  EXPECT_FALSE(sub.Latest().has_value());
  EXPECT_EQ(sub.counters().rejected, 3);
  EXPECT_EQ(sub.last_reject_reason(), "decode failed (wrong type or truncated)");
}

// Regression (found by fuzz_lcm_decode): lcm-gen's decoder threw std::length_error on a string
// length <= 0, which would have crashed the subscribing process; now a counted rejection.
TEST(MemoryBus, HostileStringLengthsAndArrayCountsAreRejectedNotFatal) {
  MemoryBus bus;
  Subscriber<estop_t> sub(bus, "E");
  estop_t e{};
  e.source = "x";
  std::vector<uint8_t> bytes(e.getEncodedSize());
  e.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  // hash (8) + utime (8) + seq (8) + instance (8), then the big-endian int32 length of `source`.
  for (int32_t len : {0, -1, -2147483647 - 1}) {
    bytes[32] = static_cast<uint8_t>(len >> 24);
    bytes[33] = static_cast<uint8_t>(len >> 16);
    bytes[34] = static_cast<uint8_t>(len >> 8);
    bytes[35] = static_cast<uint8_t>(len);
    bus.Publish("E", bytes.data(), static_cast<int>(bytes.size()));
  }
  bus.HandleAll();
  EXPECT_EQ(sub.counters().rejected, 3);
  EXPECT_FALSE(sub.Latest().has_value());
}

TEST(MemoryBus, SharedMediumConnectsSeveralEndpoints) {
  auto a = std::make_unique<MemoryBus>();
  MemoryBus b(a->medium());
  Publisher<wrench_t> pub(*a, "W");
  Subscriber<wrench_t> sub(b, "W.*");
  auto w = MakeWrench(3);
  pub.Publish(w);
  b.HandleAll();
  ASSERT_TRUE(sub.Latest());
  EXPECT_DOUBLE_EQ(sub.Latest()->msg.force[0], 3);
}

TEST(MemoryBus, QueueSubscriberKeepsEveryMessageAndBoundsTheQueue) {
  MemoryBus bus;
  Publisher<wrench_t> pub(bus, "W");
  QueueSubscriber<wrench_t> q(bus, "W", 3);
  for (int i = 0; i < 5; ++i) {
    auto w = MakeWrench(i);
    pub.Publish(w);
  }
  bus.HandleAll();
  std::vector<Sample<wrench_t>> out;
  EXPECT_EQ(q.Drain(&out), 3u);
  EXPECT_DOUBLE_EQ(out.front().msg.force[0], 2);
  EXPECT_EQ(q.counters().lost, 2);
}

// Real LCM over udpm with ttl=0 on a port of this test's own.
TEST(LcmBus, RoundTripsOverUdpmOnItsOwnThread) {
  auto bus = MakeLcmBus("udpm://239.255.76.67:7711?ttl=0");
  Subscriber<wrench_t> sub(*bus, "TP_TEST_WRENCH");
  BusThread thread(*bus);
  Publisher<wrench_t> pub(*bus, "TP_TEST_WRENCH");
  const double deadline = MonotonicSeconds() + 5.0;
  int sent = 0;
  while (sub.counters().accepted < 20 && MonotonicSeconds() < deadline) {
    auto w = MakeWrench(sent++);
    pub.Publish(w);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_GE(sub.counters().accepted, 20);
  EXPECT_EQ(sub.counters().rejected, 0);
  EXPECT_EQ(sub.counters().lost, 0);
  EXPECT_LE(sub.Latest()->msg.force[0], sent - 1);
}

TEST(LcmBus, FailsWithAClearMessageOnAnUnusableUrl) {
  try {
    MakeLcmBus("udpm://256.1.1.1:7667?ttl=0");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("udpm://256.1.1.1:7667"), std::string::npos) << what;
    EXPECT_NE(what.find("ip route add"), std::string::npos) << what;
  }
}

// Destroying a subscriber while the bus thread runs its callback must wait for the callback:
// what the callback touches may be destroyed right after (the fault test's segfault in CI).
void UnsubscribeWaitsForTheRunningCallback(Bus& bus, const std::string& channel) {
  std::atomic<bool> entered{false}, finished{false};
  std::atomic<int> calls_after{0};
  std::atomic<bool> unsubscribed{false};
  auto sub = std::make_unique<Subscriber<wrench_t>>(bus, channel);
  sub->OnMessage([&](const Sample<wrench_t>&) {
    if (unsubscribed) ++calls_after;
    if (entered.exchange(true)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    finished = true;
  });
  BusThread thread(bus);
  Publisher<wrench_t> pub(bus, channel);
  const double deadline = MonotonicSeconds() + 5.0;
  while (!entered && MonotonicSeconds() < deadline) {
    auto w = MakeWrench(1);
    pub.Publish(w);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(entered.load());
  sub.reset();  // the callback is sleeping on the bus thread now
  EXPECT_TRUE(finished.load()) << "Unsubscribe returned while the callback was still running";
  unsubscribed = true;
  for (int i = 0; i < 20; ++i) {
    auto w = MakeWrench(2);
    pub.Publish(w);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(calls_after.load(), 0);
}

TEST(MemoryBus, UnsubscribeWaitsForTheRunningCallback) {
  MemoryBus bus;
  UnsubscribeWaitsForTheRunningCallback(bus, "W");
}

TEST(LcmBus, UnsubscribeWaitsForTheRunningCallback) {
  for (const std::string url : {"udpm://239.255.76.67:7712?ttl=0", "udpm://239.255.76.67:7712?ttl=0&filter=0"}) {
    SCOPED_TRACE(url);
    auto bus = MakeLcmBus(url);
    UnsubscribeWaitsForTheRunningCallback(*bus, "TP_TEST_UNSUB");
  }
}

// A control loop dispatches its own bus between cycles (LoopTrigger with a pump,
// LoopConfig::dispatch), so one Handle() call must not dispatch a flood without end: at most 64
// messages per call; the rest are there for the next calls, none lost.
TEST(LcmBus, OneHandleDispatchesABoundedBatchAndTheNextCallsTheRest) {
  auto bus = MakeLcmBus("udpm://239.255.76.67:7716?ttl=0");
  int heard = 0;
  bus->Subscribe("TP_TEST_FLOOD", [&](const std::string&, const void*, int, double) { ++heard; });
  const char byte = 1;
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(bus->Publish("TP_TEST_FLOOD", &byte, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // all 200 queued on our side
  const int first = bus->Handle(100);
  EXPECT_EQ(first, 64);
  for (int i = 0; i < 20 && heard < 200; ++i) EXPECT_LE(bus->Handle(100), 64);
  EXPECT_EQ(heard, 200);
}

// The port of `channel`'s lane for base port `base_port` (PORT + 1000 * (i + 1)).
int LanePort(int base_port, const std::string& channel) {
  const auto& lanes = channels::Lanes();
  return base_port + 1000 * static_cast<int>(std::find(lanes.begin(), lanes.end(), channel) - lanes.begin() + 1);
}

// What tp-spy --lanes prints for upstream clients (tp foxglove listens on these).
TEST(LcmBus, LaneUrlsNameEachLaneChannelWithItsPlainUrl) {
  EXPECT_TRUE(LaneUrls("udpm://239.255.76.67:7713?ttl=0").empty());
  const auto urls = LaneUrls("udpm://239.255.76.67:7713?ttl=0&lanes=1");
  ASSERT_EQ(urls.size(), channels::Lanes().size());
  for (size_t i = 0; i < urls.size(); ++i) {
    EXPECT_EQ(urls[i].first, channels::Lanes()[i]);
    EXPECT_EQ(urls[i].second, "udpm://239.255.76.67:" +
                                  std::to_string(LanePort(7713, channels::Lanes()[i])) + "?ttl=0");
  }
  EXPECT_THROW(LaneUrls("udpm://239.255.76.67:65000?ttl=0&lanes=1"), std::invalid_argument);
}

// lanes=1: each lane channel travels on PORT + 1000 * (i + 1), the rest on PORT. Checked against
// plain LCM buses opened on those ports (what any other LCM program would see).
TEST(LcmBus, LanesCarryEachHighRateChannelOnItsOwnPort) {
  const std::string base = "udpm://239.255.76.67:7713?ttl=0";
  const auto& lanes = channels::Lanes();
  ASSERT_NE(std::find(lanes.begin(), lanes.end(), "HAPTIC_LEFT_SENSOR"), lanes.end());
  const std::string lane_url = "udpm://239.255.76.67:" + std::to_string(LanePort(7713, "HAPTIC_LEFT_SENSOR")) +
                               "?ttl=0";
  auto laned = MakeLcmBus(base + "&lanes=1");
  EXPECT_EQ(laned->url(), base + "&lanes=1");
  auto plain_base = MakeLcmBus(base);
  auto plain_lane = MakeLcmBus(lane_url);
  std::atomic<int> base_heard_lane{0}, base_heard_other{0}, lane_heard_lane{0};
  std::atomic<int> laned_all{0}, laned_literal{0};
  plain_base->Subscribe(".*", [&](const std::string& c, const void*, int, double) {
    if (c == "HAPTIC_LEFT_SENSOR") ++base_heard_lane;
    if (c == "TP_TEST_OTHER") ++base_heard_other;
  });
  plain_lane->Subscribe("HAPTIC_LEFT_SENSOR", [&](const std::string&, const void*, int, double) {
    ++lane_heard_lane;
  });
  laned->Subscribe("HAPTIC_.*|TP_TEST_OTHER", [&](const std::string&, const void*, int, double) {
    ++laned_all;
  });
  laned->Subscribe("HAPTIC_LEFT_SENSOR", [&](const std::string&, const void*, int, double) {
    ++laned_literal;
  });
  BusThread t1(*plain_base), t2(*plain_lane), t3(*laned);
  auto sender = MakeLcmBus(base + "&lanes=1");
  const uint8_t bytes[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  const double deadline = MonotonicSeconds() + 5.0;
  while ((lane_heard_lane < 20 || base_heard_other < 20 || laned_all < 40 || laned_literal < 20) &&
         MonotonicSeconds() < deadline) {
    sender->Publish("HAPTIC_LEFT_SENSOR", bytes, sizeof(bytes));
    sender->Publish("TP_TEST_OTHER", bytes, sizeof(bytes));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_GE(lane_heard_lane.load(), 20);
  EXPECT_GE(base_heard_other.load(), 20);
  EXPECT_EQ(base_heard_lane.load(), 0) << "a lane channel reached the base port";
  EXPECT_GE(laned_literal.load(), 20);
  EXPECT_GE(laned_all.load(), 40) << "a pattern must hear the base port and the lanes it matches";
}

// The transport knows no channel of the application: the lanes are the list its caller gives.
TEST(LcmBus, LanesAreTheChannelsTheCallerGives) {
  const std::string base = "udpm://239.255.76.67:7710?ttl=0";
  const std::vector<std::string> lanes{"TP_TEST_LANE_A", "TP_TEST_LANE_B"};
  const auto urls = LaneUrls(base + "&lanes=1", lanes);
  ASSERT_EQ(urls.size(), 2u);
  EXPECT_EQ(urls[1].first, "TP_TEST_LANE_B");
  EXPECT_EQ(urls[1].second, "udpm://239.255.76.67:9710?ttl=0");
  auto laned = MakeLcmBus(base + "&lanes=1", lanes);
  auto plain_base = MakeLcmBus(base, std::vector<std::string>{});
  auto plain_lane = MakeLcmBus(urls[1].second, std::vector<std::string>{});
  std::atomic<int> base_heard_b{0}, base_heard_app{0}, lane_heard_b{0};
  plain_base->Subscribe(".*", [&](const std::string& c, const void*, int, double) {
    if (c == "TP_TEST_LANE_B") ++base_heard_b;
    if (c == "HAPTIC_LEFT_SENSOR") ++base_heard_app;  // an application lane, not one of this list
  });
  plain_lane->Subscribe("TP_TEST_LANE_B", [&](const std::string&, const void*, int, double) {
    ++lane_heard_b;
  });
  BusThread t1(*plain_base), t2(*plain_lane);
  const uint8_t bytes[4] = {1, 2, 3, 4};
  const double deadline = MonotonicSeconds() + 5.0;
  while ((lane_heard_b < 20 || base_heard_app < 20) && MonotonicSeconds() < deadline) {
    laned->Publish("TP_TEST_LANE_B", bytes, sizeof(bytes));
    laned->Publish("HAPTIC_LEFT_SENSOR", bytes, sizeof(bytes));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_GE(lane_heard_b.load(), 20);
  EXPECT_GE(base_heard_app.load(), 20);
  EXPECT_EQ(base_heard_b.load(), 0) << "a lane of the given list reached the base port";
}

TEST(LcmBus, RefusesAMalformedLanesOption) {
  for (const std::string url : {"udpm://239.255.76.67:7667?ttl=0&lanes=yes",
                                "udpm://239.255.76.67:65000?ttl=0&lanes=1", "memq://?lanes=1"}) {
    try {
      MakeLcmBus(url);
      ADD_FAILURE() << "expected an exception for " << url;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(url), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("lanes"), std::string::npos) << e.what();
    }
  }
}

TEST(LcmBus, LanesRefuseAMalformedPatternWithAClearMessage) {
  auto bus = MakeLcmBus("udpm://239.255.76.67:7715?ttl=0&lanes=1");
  try {
    bus->Subscribe("HAPTIC_(", [](const std::string&, const void*, int, double) {});
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'HAPTIC_('"), std::string::npos) << e.what();
  }
  // The bus still works after the refusal.
  std::atomic<int> got{0};
  bus->Subscribe("HAPTIC_LEFT_.*", [&](const std::string&, const void*, int, double) { ++got; });
  BusThread thread(*bus);
  const uint8_t bytes[4] = {1, 2, 3, 4};
  const double deadline = MonotonicSeconds() + 5.0;
  while (got < 5 && MonotonicSeconds() < deadline) {
    bus->Publish("HAPTIC_LEFT_STATE", bytes, sizeof(bytes));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(got.load(), 5);
}

// The laned bus keeps the contract of Unsubscribe on lanes too.
TEST(LcmBus, LanedUnsubscribeWaitsForTheRunningCallback) {
  auto bus = MakeLcmBus("udpm://239.255.76.67:7714?ttl=0&lanes=1");
  UnsubscribeWaitsForTheRunningCallback(*bus, "REMOTE_LEFT_WRENCH");
}

int ThreadCount() {
  int n = 0;
  DIR* d = opendir("/proc/self/task");
  while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
  closedir(d);
  return n;
}

// Dispatches `bus` on this thread until `done` or 5 s.
template <typename Done>
void HandleUntil(Bus& bus, Done done) {
  const double deadline = MonotonicSeconds() + 5.0;
  while (!done() && MonotonicSeconds() < deadline) bus.Handle(10);
}

// A lane is read on the dispatching thread itself: subscribing to a lane channel and receiving on
// it starts no thread (LCM's udpm provider would start its receive thread), and what any plain
// LCM program publishes on the lane's port arrives byte for byte: a short message and one of
// 20 kB, which LCM sends in fragments ("LC03") that the lane puts back together.
TEST(LcmBus, ALaneIsReadOnTheDispatchingThreadAndSpeaksLcmsOwnDatagrams) {
  const int base_port = 7717;
  const std::string channel = "HAPTIC_LEFT_SENSOR";
  auto laned = MakeLcmBus("udpm://239.255.76.67:" + std::to_string(base_port) + "?ttl=0&lanes=1", false);
  const int threads_before = ThreadCount();
  std::vector<std::vector<uint8_t>> got;
  laned->Subscribe(channel, [&](const std::string& c, const void* d, int n, double) {
    EXPECT_EQ(c, channel);
    got.emplace_back(static_cast<const uint8_t*>(d), static_cast<const uint8_t*>(d) + n);
  });
  auto plain = MakeLcmBus("udpm://239.255.76.67:" + std::to_string(LanePort(base_port, channel)) + "?ttl=0", false);
  std::vector<uint8_t> small(100), large(20000);
  for (size_t i = 0; i < small.size(); ++i) small[i] = static_cast<uint8_t>(i * 7);
  for (size_t i = 0; i < large.size(); ++i) large[i] = static_cast<uint8_t>(i * 13 + i / 256);
  bool small_ok = false, large_ok = false;
  const double deadline = MonotonicSeconds() + 5.0;
  while (!(small_ok && large_ok) && MonotonicSeconds() < deadline) {
    ASSERT_TRUE(plain->Publish(channel, small.data(), static_cast<int>(small.size())));
    ASSERT_TRUE(plain->Publish(channel, large.data(), static_cast<int>(large.size())));
    laned->Handle(20);
    for (const auto& m : got) {
      small_ok = small_ok || m == small;
      large_ok = large_ok || m == large;
      EXPECT_TRUE(m == small || m == large) << "a message of " << m.size() << " bytes that was never sent";
    }
    got.clear();
  }
  EXPECT_TRUE(small_ok);
  EXPECT_TRUE(large_ok) << "a fragmented message did not arrive whole";
  EXPECT_EQ(ThreadCount(), threads_before) << "receiving on a lane started a thread";
}

// Datagrams on a lane's port that are not LCM messages (bad magic, too short, no channel name,
// fragments out of range, of a message that never completes or that do not add up to it) are dropped without a crash and
// without delivering anything; the next proper message still arrives.
// Sends raw datagrams to a lane's multicast port on this host (ttl 0).
using RawLaneSender = testutil::RawSender;

TEST(LcmBus, ALaneDropsDatagramsThatAreNotLcmMessages) {
  const int base_port = 7718;
  const std::string channel = "REMOTE_LEFT_WRENCH";
  const int port = LanePort(base_port, channel);
  auto laned = MakeLcmBus("udpm://239.255.76.67:" + std::to_string(base_port) + "?ttl=0&lanes=1", false);
  std::vector<std::vector<uint8_t>> got;
  laned->Subscribe(".*", [&](const std::string&, const void* d, int n, double) {
    got.emplace_back(static_cast<const uint8_t*>(d), static_cast<const uint8_t*>(d) + n);
  });
  RawLaneSender raw(port);
  const auto send = [&](const std::vector<uint8_t>& bytes) { raw.Send(bytes); };
  const std::vector<uint8_t> name(channel.begin(), channel.end());
  std::vector<uint8_t> no_nul = {'L', 'C', '0', '2', 0, 0, 0, 1};
  no_nul.insert(no_nul.end(), 80, 'A');  // a "channel name" longer than LCM allows, never ended
  // LC03: seqno 2, size 10, offset 0, fragment 5 of 2 (index out of range)
  const std::vector<uint8_t> bad_index = {'L', 'C', '0', '3', 0, 0, 0, 2, 0, 0, 0, 10, 0, 0, 0, 0, 0, 5, 0, 2};
  // LC03: seqno 3, size 4, fragment 1 of 2 at offset 2 with 8 bytes (beyond the message)
  std::vector<uint8_t> beyond = {'L', 'C', '0', '3', 0, 0, 0, 3, 0, 0, 0, 4, 0, 0, 0, 2, 0, 1, 0, 2};
  beyond.insert(beyond.end(), 8, 9);
  // LC03: seqno 4, size 4, fragment 1 of 2 (the first never comes)
  std::vector<uint8_t> orphan = {'L', 'C', '0', '3', 0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 0, 0, 1, 0, 2, 1, 2, 3, 4};
  // LC03: seqno 5, size 6, two fragments of 2 and 1 bytes (they do not add up to 6)
  std::vector<uint8_t> gap0 = {'L', 'C', '0', '3', 0, 0, 0, 5, 0, 0, 0, 6, 0, 0, 0, 0, 0, 0, 0, 2};
  gap0.insert(gap0.end(), name.begin(), name.end());
  gap0.insert(gap0.end(), {0, 7, 7});
  const std::vector<uint8_t> gap1 = {'L', 'C', '0', '3', 0, 0, 0, 5, 0, 0, 0, 6, 0, 0, 0, 4, 0, 1, 0, 2, 8};
  // LC03: seqno 6, size 6, fragments of 4 and 2 bytes at offsets 0 and 2: they add up to 6 but
  // overlap, and bytes 4..5 would be left from an earlier message.
  std::vector<uint8_t> overlap0 = {'L', 'C', '0', '3', 0, 0, 0, 6, 0, 0, 0, 6, 0, 0, 0, 0, 0, 0, 0, 2};
  overlap0.insert(overlap0.end(), name.begin(), name.end());
  overlap0.insert(overlap0.end(), {0, 1, 1, 1, 1});
  const std::vector<uint8_t> overlap1 = {'L', 'C', '0', '3', 0, 0, 0, 6, 0, 0, 0, 6, 0, 0, 0, 2, 0, 1, 0, 2, 2, 2};
  for (int i = 0; i < 3; ++i) {
    send(overlap0);
    send(overlap1);
    send(gap0);
    send(gap1);
    send({1, 2, 3});
    send({'X', 'X', 'X', 'X', 0, 0, 0, 1, 'A', 0, 5});
    send(no_nul);
    send(bad_index);
    send(beyond);
    send(orphan);
  }
  std::vector<uint8_t> good = {'L', 'C', '0', '2', 0, 0, 0, 9};
  good.insert(good.end(), name.begin(), name.end());
  good.push_back(0);
  good.insert(good.end(), {42, 43, 44});
  send(good);
  HandleUntil(*laned, [&] { return !got.empty(); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], (std::vector<uint8_t>{42, 43, 44}));
}

// A duplicate first fragment that names another channel renames nothing: the message is
// delivered once, on the channel of the first copy.
TEST(LcmBus, ADuplicateFirstFragmentDoesNotRenameTheMessage) {
  const int base_port = 7717;
  const std::string channel = "REMOTE_LEFT_WRENCH";
  auto laned = MakeLcmBus("udpm://239.255.76.67:" + std::to_string(base_port) + "?ttl=0&lanes=1", false);
  std::vector<std::string> got;
  laned->Subscribe(".*", [&](const std::string& c, const void*, int n, double) { got.push_back(c + ":" + std::to_string(n)); });
  RawLaneSender raw(LanePort(base_port, channel));
  auto first = [&](const std::string& name) {  // LC03 seqno 8, size 4, fragment 0 of 2: 2 bytes
    std::vector<uint8_t> f = {'L', 'C', '0', '3', 0, 0, 0, 8, 0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 2};
    f.insert(f.end(), name.begin(), name.end());
    f.insert(f.end(), {0, 5, 6});
    return f;
  };
  const std::vector<uint8_t> second = {'L', 'C', '0', '3', 0, 0, 0, 8, 0, 0, 0, 4, 0, 0, 0, 2, 0, 1, 0, 2, 7, 8};
  for (const auto& d : {first(channel), first("HAPTIC_LEFT_STATE"), second}) raw.Send(d);
  HandleUntil(*laned, [&] { return !got.empty(); });
  ASSERT_EQ(got, (std::vector<std::string>{channel + ":4"}));
}

extern "C" void IgnoreSignal(int) {}

// A signal that interrupts the wait (the stop request of a process, SIGTERM) is not a transport
// error: Handle returns 0 as on a timeout, on one port and on lanes, so a loop that dispatches its
// own bus does not log that its inputs will go stale while it stops.
TEST(LcmBus, ASignalDuringTheWaitIsNoError) {
  struct sigaction sa {}, old {};
  sa.sa_handler = IgnoreSignal;
  sigemptyset(&sa.sa_mask);
  ASSERT_EQ(sigaction(SIGUSR1, &sa, &old), 0);
  for (const std::string url : {"udpm://239.255.76.67:7719?ttl=0", "udpm://239.255.76.67:7719?ttl=0&filter=0",
                                "udpm://239.255.76.67:7719?ttl=0&lanes=1"}) {
    auto bus = MakeLcmBus(url, false);
    bus->Subscribe("REMOTE_LEFT_WRENCH", [](const std::string&, const void*, int, double) {});
    bus->Subscribe("TP_TEST_QUIET", [](const std::string&, const void*, int, double) {});
    const pthread_t self = pthread_self();
    std::thread killer([self] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      pthread_kill(self, SIGUSR1);
    });
    const double start = MonotonicSeconds();
    const int r = bus->Handle(3000);
    killer.join();
    EXPECT_EQ(r, 0) << url;
    EXPECT_LT(MonotonicSeconds() - start, 2.9) << url << ": the signal did not end the wait";
  }
  sigaction(SIGUSR1, &old, nullptr);
}

}  // namespace
}  // namespace tp
