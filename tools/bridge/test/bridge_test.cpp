// The bridge logic with two bridges wired back to back through a scripted wire (no sockets, fake
// time): forwarding choice, rate limiting, events, loss/reorder accounting, loop prevention,
// pings, malformed input, peer restarts, link state.
#include "tools/bridge/bridge.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"

namespace tp::bridge {
namespace {

struct Published {
  std::string channel;
  std::vector<uint8_t> payload;
  double t;
};

struct InFlight {
  double deliver_s;
  std::vector<uint8_t> data;
};

// One bridge of the pair with what it republished.
struct Side {
  std::unique_ptr<Bridge> bridge;
  std::vector<Published> published;
  std::deque<InFlight> outbox;         // datagrams on the wire towards the other side
  int64_t sent = 0;                    // datagrams handed to the wire
  // Decides the fate of the k-th datagram this side sends: false drops it.
  std::function<bool(int64_t k, const uint8_t*, int)> keep = [](int64_t, const uint8_t*, int) {
    return true;
  };
};

std::vector<uint8_t> Payload(int value, int size = 16) {
  std::vector<uint8_t> p(size, 0);
  for (int i = 0; i < 4 && i < size; ++i) p[i] = static_cast<uint8_t>(value >> (8 * (3 - i)));
  return p;
}
int Value(const std::vector<uint8_t>& p) { return (p[0] << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }

class BridgePairTest : public ::testing::Test {
 protected:
  const std::string kRules = R"(
peer: "h:1"
to_peer:
  - {channel: TP_ESTOP, kind: event, copies: 2}
  - {channel: TP_HEARTBEAT, kind: event}
  - {channel: "STATE_LIMITED", max_rate_hz: 100}
  - {channel: "STATE_.*"}
from_peer:
  - {channel: TP_ESTOP}
  - {channel: TP_HEARTBEAT}
  - {channel: "STATE_.*"}
ping_rate_hz: 10
link_timeout_s: 0.5
rate_window_s: 0.2
)";

  void Make(const std::string& yaml_a, const std::string& yaml_b) {
    Build(&a_, yaml_a, 1);
    Build(&b_, yaml_b, 2);
  }
  void Build(Side* s, const std::string& yaml, uint32_t id) {
    const BridgeConfig cfg = LoadBridgeConfig(ConfigNode::LoadString(yaml));
    s->bridge = std::make_unique<Bridge>(
        cfg,
        [this, s](const uint8_t* d, int n) {
          if (s->keep(s->sent++, d, n)) s->outbox.push_back({now_ + one_way_s_, {d, d + n}});
          return SendResult::kSent;
        },
        [this, s](const std::string& ch, const void* d, int n) {
          const auto* p = static_cast<const uint8_t*>(d);
          s->published.push_back({ch, {p, p + n}, now_});
          return true;
        },
        id);
  }
  // Delivers what is due on both wires, then polls both bridges.
  void Deliver() {
    for (auto [from, to] : {std::pair{&a_, &b_}, std::pair{&b_, &a_}}) {
      while (!from->outbox.empty() && from->outbox.front().deliver_s <= now_ + 1e-12) {
        const auto d = std::move(from->outbox.front().data);
        from->outbox.pop_front();
        to->bridge->OnDatagram(d.data(), static_cast<int>(d.size()), now_, 0);
      }
    }
    a_.bridge->Poll(now_);
    b_.bridge->Poll(now_);
  }
  void Advance(double seconds, double tick = 1e-3) {
    const double end = now_ + seconds;
    while (now_ < end - 1e-12) {
      now_ += tick;
      Deliver();
    }
  }
  void LocalA(const std::string& ch, const std::vector<uint8_t>& p) {
    a_.bridge->OnLocal(ch, p.data(), static_cast<int>(p.size()), now_);
  }
  std::vector<Published> At(const Side& s, const std::string& ch) const {
    std::vector<Published> out;
    for (const auto& p : s.published)
      if (p.channel == ch) out.push_back(p);
    return out;
  }

  Side a_, b_;
  double now_ = 0;
  double one_way_s_ = 0;
};

TEST_F(BridgePairTest, ForwardsTheChosenChannelsOnly) {
  // B accepts STATE_.* but not TP_HEARTBEAT, A does not forward OTHER at all.
  Make(kRules, "peer: 'h:1'\nfrom_peer: [{channel: 'STATE_.*'}]\n");
  LocalA("STATE_X", Payload(1));
  LocalA("OTHER", Payload(2));
  LocalA("TP_HEARTBEAT", Payload(3));
  Advance(0.01);
  ASSERT_EQ(b_.published.size(), 1u);
  EXPECT_EQ(b_.published[0].channel, "STATE_X");
  EXPECT_EQ(b_.published[0].payload, Payload(1));
  EXPECT_EQ(b_.bridge->counters().rx_rejected_channel, 1);  // TP_HEARTBEAT refused by B
  EXPECT_EQ(a_.bridge->counters().tx_messages, 2);           // OTHER never left A
}

TEST_F(BridgePairTest, RateLimitSendsAtMostTheRateAndTheLatestValueWins) {
  Make(kRules, kRules);
  const int n = 1000;  // 1 kHz for 1 s into a 100 Hz limit
  std::vector<double> sent_at;
  for (int i = 0; i < n; ++i) {
    LocalA("STATE_LIMITED", Payload(i));
    Advance(1e-3);
  }
  Advance(0.05);  // the held value goes out in its slot
  const auto got = At(b_, "STATE_LIMITED");
  // In any window of T seconds at most floor(T * rate) + 1 sends; the grid keeps it at the rate.
  EXPECT_LE(got.size(), 101u);
  EXPECT_GE(got.size(), 100u);
  for (size_t i = 1; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].t - got[i - 1].t, 0.010, 1e-6) << i;
    EXPECT_GT(Value(got[i].payload), Value(got[i - 1].payload));
  }
  EXPECT_EQ(Value(got.back().payload), n - 1);  // the last value is never lost
  const auto c = a_.bridge->counters();
  EXPECT_EQ(c.tx_messages + c.tx_coalesced, n);
  // Unlimited state channels pass everything.
  for (int i = 0; i < 300; ++i) {
    LocalA("STATE_FREE", Payload(i));
    Advance(1e-3);
  }
  EXPECT_EQ(At(b_, "STATE_FREE").size(), 300u);
}

TEST_F(BridgePairTest, EventsAreNeverRateLimitedAndCopiesAreDeliveredOnce) {
  Make(kRules, kRules);
  for (int i = 0; i < 50; ++i) LocalA("TP_ESTOP", Payload(i));  // a burst in one instant
  Advance(0.002);
  const auto got = At(b_, "TP_ESTOP");
  ASSERT_EQ(got.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(Value(got[i].payload), i);
  const auto cb = b_.bridge->counters();
  EXPECT_EQ(cb.rx_duplicates, 50);  // the second copy of each
  EXPECT_EQ(cb.rx_lost, 0);
  EXPECT_EQ(a_.bridge->counters().tx_coalesced, 0);
}

TEST_F(BridgePairTest, AnEventSurvivesTheLossOfOneCopy) {
  Make(kRules, kRules);
  Advance(0.002);  // first pings out of the way
  const int64_t first = a_.sent;
  a_.keep = [first](int64_t k, const uint8_t*, int) { return k != first; };  // first copy lost
  LocalA("TP_ESTOP", Payload(7));
  Advance(0.002);
  ASSERT_EQ(At(b_, "TP_ESTOP").size(), 1u);
  EXPECT_EQ(b_.bridge->counters().rx_lost, 0);  // the seq arrived (in its second copy)
}

TEST_F(BridgePairTest, CountsEveryLostDatagram) {
  Make(kRules, kRules);
  int dropped = 0, dropped_data = 0;
  a_.keep = [&](int64_t k, const uint8_t* d, int) {
    if (k % 10 == 3) {
      ++dropped;
      dropped_data += d[5] == static_cast<uint8_t>(DatagramType::kData);
      return false;
    }
    return true;
  };
  for (int i = 0; i < 500; ++i) {
    LocalA("STATE_FREE", Payload(i));
    Advance(1e-3);
  }
  a_.keep = [](int64_t, const uint8_t*, int) { return true; };
  LocalA("STATE_FREE", Payload(500));  // closes the last gap
  Advance(0.002);
  const auto cb = b_.bridge->counters();
  EXPECT_EQ(cb.rx_lost, dropped);
  EXPECT_EQ(cb.rx_datagrams, a_.sent - dropped - static_cast<int64_t>(a_.outbox.size()));
  EXPECT_EQ(static_cast<int>(At(b_, "STATE_FREE").size()), 501 - dropped_data);
  EXPECT_GT(dropped_data, 40);
  EXPECT_NEAR(cb.rx_loss_ratio, 0.1, 0.02);  // the last full 1 s window
}

TEST_F(BridgePairTest, ALateStateValueIsDroppedButALateEventIsDelivered) {
  Make(kRules, kRules);
  Advance(0.01);  // the link is up
  // Hold back the first of two datagrams and deliver it after the second.
  std::vector<std::vector<uint8_t>> held;
  for (const std::string ch : {"STATE_FREE", "TP_HEARTBEAT"}) {
    held.clear();
    a_.keep = [&held](int64_t, const uint8_t* d, int n) {
      if (held.empty()) {
        held.emplace_back(d, d + n);
        return false;
      }
      return true;
    };
    LocalA(ch, Payload(1));
    LocalA(ch, Payload(2));
    Advance(0.001);
    a_.keep = [](int64_t, const uint8_t*, int) { return true; };
    b_.bridge->OnDatagram(held[0].data(), static_cast<int>(held[0].size()), now_, 0);
  }
  const auto state = At(b_, "STATE_FREE");
  ASSERT_EQ(state.size(), 1u);
  EXPECT_EQ(Value(state[0].payload), 2);  // the older value would move the state backwards
  const auto events = At(b_, "TP_HEARTBEAT");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(Value(events[1].payload), 1);
  const auto cb = b_.bridge->counters();
  EXPECT_EQ(cb.rx_stale, 1);
  EXPECT_EQ(cb.rx_reordered, 2);
  EXPECT_EQ(cb.rx_lost, 0);
}

TEST_F(BridgePairTest, PingsMeasureTheRoundTripTime) {
  Make(kRules, kRules);
  one_way_s_ = 0.050;
  Advance(0.5);
  for (const Side* s : {&a_, &b_}) {
    const auto c = s->bridge->counters();
    // 50 ms each way on a 1 ms clock: the pong is seen 100 ms (+ < 1 tick) after the ping.
    EXPECT_NEAR(c.rtt_last_ms, 100.0, 1.01);
    EXPECT_NEAR(c.rtt_ms, 100.0, 1.01);
    EXPECT_TRUE(c.link_up);
  }
}

TEST_F(BridgePairTest, LinkGoesDownWhenThePeerFallsSilentAndComesBack) {
  Make(kRules, kRules);
  Advance(0.2);
  EXPECT_TRUE(b_.bridge->counters().link_up);
  a_.keep = [](int64_t, const uint8_t*, int) { return false; };
  Advance(0.6);  // > link_timeout_s 0.5
  auto c = b_.bridge->counters();
  EXPECT_FALSE(c.link_up);
  EXPECT_EQ(c.link_down_events, 1);
  a_.keep = [](int64_t, const uint8_t*, int) { return true; };
  Advance(0.2);
  c = b_.bridge->counters();
  EXPECT_TRUE(c.link_up);
  EXPECT_GT(c.rx_lost, 0);  // the pings of the silent period
}

TEST_F(BridgePairTest, APeerRestartIsNotCountedAsLoss) {
  Make(kRules, kRules);
  for (int i = 0; i < 20; ++i) {
    LocalA("STATE_FREE", Payload(i));
    Advance(1e-3);
  }
  // A restarts: new sender id, link seq from 0 again.
  Build(&a_, kRules, 99);
  for (int i = 0; i < 20; ++i) {
    LocalA("STATE_FREE", Payload(100 + i));
    Advance(1e-3);
  }
  const auto c = b_.bridge->counters();
  EXPECT_EQ(c.rx_peer_restarts, 1);
  EXPECT_EQ(c.rx_lost, 0);
  EXPECT_EQ(c.rx_reordered, 0);
  EXPECT_EQ(c.rx_stale, 0);  // the new stream's values are not "older" than the old stream's
  EXPECT_EQ(At(b_, "STATE_FREE").size(), 40u);
}

TEST_F(BridgePairTest, MalformedAndOversizedInputIsCountedNotFatal) {
  Make(kRules + "max_datagram_bytes: 200\n", kRules);
  LocalA("STATE_FREE", std::vector<uint8_t>(200));  // 32 + 10 + 200 > 200
  EXPECT_EQ(a_.bridge->counters().tx_oversized, 1);
  const uint8_t junk[40] = {'T', 'P', 'B', 'R', 9};
  b_.bridge->OnDatagram(junk, sizeof(junk), now_, 0);
  b_.bridge->OnDatagram(junk, 3, now_, 0);
  b_.bridge->OnRejectedDatagram(true);
  b_.bridge->OnRejectedDatagram(false);
  const auto c = b_.bridge->counters();
  EXPECT_EQ(c.rx_malformed, 3);
  EXPECT_EQ(c.rx_foreign, 1);
  EXPECT_EQ(b_.bridge->last_reject_reason(), "oversized (truncated by the socket)");
  LocalA("STATE_FREE", Payload(5));
  Advance(0.002);
  EXPECT_EQ(At(b_, "STATE_FREE").size(), 1u);  // still working
}

TEST_F(BridgePairTest, APongThatAnswersNoPingIsRejected) {
  Make(kRules, kRules);
  uint8_t ping[kPingPayloadBytes];
  EncodePing({12345, 0}, ping);  // A never sent ping 12345
  DatagramHeader h;
  h.type = DatagramType::kPong;
  h.sender_id = 2;
  uint8_t d[64];
  const int n = EncodeDatagram(h, {}, ping, kPingPayloadBytes, d, sizeof(d));
  a_.bridge->OnDatagram(d, n, now_, 0);
  EXPECT_EQ(a_.bridge->counters().rx_malformed, 1);
  EXPECT_EQ(a_.bridge->counters().rtt_ms, -1);
}

// Loop prevention on real (in-memory) LCM networks: both bridges forward TP_HEARTBEAT both ways;
// what a bridge republishes comes back to its own subscription and must not be sent back.
TEST(BridgeLoopTest, ARepublishedMessageIsNotForwardedBack) {
  MemoryBus net_a, net_b;
  BridgeConfig cfg = LoadBridgeConfig(ConfigNode::LoadString(R"(
peer: "h:1"
to_peer: [{channel: TP_ESTOP, kind: event}, {channel: TP_HEARTBEAT, kind: event}]
from_peer: [{channel: TP_HEARTBEAT}]
)"));
  std::deque<std::vector<uint8_t>> to_b, to_a;
  Bridge a(cfg, [&](const uint8_t* d, int n) { to_b.emplace_back(d, d + n); return SendResult::kSent; },
           [&](const std::string& c, const void* d, int n) { return net_a.Publish(c, d, n); }, 1);
  Bridge b(cfg, [&](const uint8_t* d, int n) { to_a.emplace_back(d, d + n); return SendResult::kSent; },
           [&](const std::string& c, const void* d, int n) { return net_b.Publish(c, d, n); }, 2);
  net_a.Subscribe(a.LocalSubscription(), [&](const std::string& c, const void* d, int n, double t) {
    a.OnLocal(c, d, n, t);
  });
  net_b.Subscribe(b.LocalSubscription(), [&](const std::string& c, const void* d, int n, double t) {
    b.OnLocal(c, d, n, t);
  });
  int heard_on_b = 0;
  net_b.Subscribe("TP_HEARTBEAT", [&](const std::string&, const void*, int, double) { ++heard_on_b; });
  auto pump = [&] {
    for (int round = 0; round < 10; ++round) {
      net_a.HandleAll();
      net_b.HandleAll();
      while (!to_b.empty()) {
        b.OnDatagram(to_b.front().data(), static_cast<int>(to_b.front().size()), 0, 0);
        to_b.pop_front();
      }
      while (!to_a.empty()) {
        a.OnDatagram(to_a.front().data(), static_cast<int>(to_a.front().size()), 0, 0);
        to_a.pop_front();
      }
    }
  };
  const std::vector<uint8_t> hb = Payload(42);
  net_a.Publish("TP_HEARTBEAT", hb.data(), static_cast<int>(hb.size()));
  pump();
  EXPECT_EQ(heard_on_b, 1);                 // crossed once
  EXPECT_EQ(b.counters().echo_suppressed, 1);
  EXPECT_EQ(b.counters().tx_messages, 0);   // and did not come back
  EXPECT_EQ(a.counters().rx_messages, 0);
  // A heartbeat published on B's own network is forwarded as usual.
  const std::vector<uint8_t> own = Payload(43);
  net_b.Publish("TP_HEARTBEAT", own.data(), static_cast<int>(own.size()));
  pump();
  EXPECT_EQ(b.counters().tx_messages, 1);
  EXPECT_EQ(a.counters().rx_messages, 1);
  EXPECT_EQ(a.counters().echo_suppressed, 1);
  EXPECT_EQ(b.LocalSubscription(), "((TP_ESTOP)|(TP_HEARTBEAT))");
}

}  // namespace
}  // namespace tp::bridge
