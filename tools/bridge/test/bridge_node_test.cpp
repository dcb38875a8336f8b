// BridgeNode over real UDP on 127.0.0.1 with in-memory LCM networks on both ends: end-to-end
// forwarding with emulated delay and loss, heartbeat and statistics, hostile datagrams.
#include "tools/bridge/bridge_node.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "common/runtime/clock.hpp"
#include "tp/wrench_t.hpp"

namespace tp::bridge {
namespace {

// Ports of the bridge range (DEVELOPING.md), one pair per test so ctest may run them in parallel.
constexpr int kPortA = 7826, kPortB = 7827, kPortLone = 7828, kPortFake = 7829;

// Runs a node on its own thread; stops and joins it on scope exit (also when an assertion fails).
class Running {
 public:
  explicit Running(BridgeNode& node) : node_(node), thread_([this] { node_.Run(); }) {}
  ~Running() {
    node_.Stop();
    thread_.join();
  }

 private:
  BridgeNode& node_;
  std::thread thread_;
};

bool WaitFor(const std::function<bool()>& cond, double timeout_s = 10.0) {
  const double deadline = MonotonicSeconds() + timeout_s;
  while (MonotonicSeconds() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}

BridgeConfig Config(const std::string& yaml) {
  return LoadBridgeConfig(ConfigNode::LoadString(yaml));
}

// Latest heartbeat per process seen on a bus.
class HeartbeatWatch {
 public:
  explicit HeartbeatWatch(Bus& bus) {
    bus.Subscribe(channels::kHeartbeat, [this](const std::string&, const void* d, int n, double) {
      heartbeat_t m;
      if (m.decode(d, 0, n) != n) return;
      std::lock_guard<std::mutex> lock(mutex_);
      latest_[m.process] = m;
    });
  }
  std::optional<heartbeat_t> Get(const std::string& process) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = latest_.find(process);
    if (it == latest_.end()) return std::nullopt;
    return it->second;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, heartbeat_t> latest_;
};

TEST(BridgeNodeTest, ForwardsOverUdpWithEmulatedDelayAndCountsTheEmulatedLoss) {
  MemoryBus net_a, net_b;
  BridgeConfig ca = Config(R"(
name: bridge-a
listen: "127.0.0.1:7826"
peer: "127.0.0.1:7827"
to_peer: [{channel: STATE_X}, {channel: TP_HEARTBEAT, kind: event}]
from_peer: [{channel: TP_HEARTBEAT}]
emulation: {delay_ms: 20, loss: 0.2, seed: 3}
)");
  BridgeConfig cb = Config(R"(
name: bridge-b
listen: "127.0.0.1:7827"
peer: "127.0.0.1:7826"
to_peer: [{channel: TP_HEARTBEAT, kind: event}]
from_peer: [{channel: STATE_X}, {channel: TP_HEARTBEAT}]
)");
  ASSERT_EQ(ca.listen_port, kPortA);
  ASSERT_EQ(cb.listen_port, kPortB);
  Subscriber<wrench_t> rx(net_b, "STATE_X");
  HeartbeatWatch hb_a(net_a);
  BridgeNode a(ca, net_a), b(cb, net_b);
  Running run_a(a), run_b(b);  // each node runs the bus thread of its network

  ASSERT_TRUE(WaitFor([&] { return a.Stats().link_up && b.Stats().link_up; }));
  Publisher<wrench_t> tx(net_a, "STATE_X");
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    wrench_t w{};
    w.force[0] = i;
    w.valid = true;
    tx.Publish(w);
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // paces the generator
  }
  // Pings keep flowing, so every gap closes: the receiver's loss equals the emulated loss.
  ASSERT_TRUE(WaitFor([&] {
    return b.Stats().rx_lost == a.Stats().tx_emulated_lost && a.Stats().tx_emulated_lost > 0 &&
           rx.counters().accepted > 0;
  })) << "rx_lost " << b.Stats().rx_lost << " emulated " << a.Stats().tx_emulated_lost;
  const RxCounters got = rx.counters();
  // Binomial(400, 0.8): mean 320, sigma 8; 6 sigma.
  EXPECT_NEAR(static_cast<double>(got.accepted), 0.8 * n, 48);
  EXPECT_LE(got.accepted + got.lost, n);
  EXPECT_EQ(got.rejected, 0);

  const bridge_stats_t sa = a.Stats(), sb = b.Stats();
  // One way A -> B is 20 ms longer than B -> A; both bridges share this host's clock.
  EXPECT_GE(sb.one_way_delay_ms, 19.0);
  EXPECT_LT(sb.one_way_delay_ms, 35.0);
  EXPECT_GE(sa.rtt_last_ms, 20.0);
  EXPECT_LT(sa.rtt_last_ms, 60.0);
  EXPECT_TRUE(sa.flags & bridge_stats_t::FLAG_EMULATION);
  EXPECT_FALSE(sb.flags & bridge_stats_t::FLAG_EMULATION);
  EXPECT_EQ(sb.rx_malformed, 0);
  EXPECT_EQ(sb.rx_foreign, 0);

  // B's heartbeat crossed to A's network, RUNNING, carrying its receive counters.
  ASSERT_TRUE(WaitFor([&] {
    auto h = hb_a.Get("bridge-b");
    return h && h->state == heartbeat_t::RUNNING && h->rx_lost == b.Stats().rx_lost;
  }));
  EXPECT_GT(hb_a.Get("bridge-b")->rx_messages, 300);
}

// A bridge whose peer is a plain socket of the test: garbage from the peer's address is counted
// as malformed, datagrams from elsewhere as foreign, a valid datagram is republished.
TEST(BridgeNodeTest, CountsHostileDatagramsAndKeepsWorking) {
  MemoryBus net;
  HeartbeatWatch hb(net);
  std::atomic<int> good{0};
  net.Subscribe("GOOD", [&](const std::string&, const void*, int n, double) {
    if (n == 5) ++good;
  });
  BridgeNode node(Config(R"(
name: lone
listen: "127.0.0.1:7828"
peer: "127.0.0.1:7829"
from_peer: [{channel: GOOD}]
)"),
                  net);
  Running running(node);

  auto make_socket = [](int port) {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0) << "port " << port;
    return fd;
  };
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(kPortLone);
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  auto send = [&](int fd, const uint8_t* d, int n) {
    sendto(fd, d, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
  };
  const int peer_fd = make_socket(kPortFake);
  const int other_fd = make_socket(0);

  ASSERT_TRUE(WaitFor([&] {
    auto h = hb.Get("lone");
    return h && h->state == heartbeat_t::STARTING;  // no peer yet
  }));
  const uint8_t junk[64] = {'n', 'o', 'p', 'e'};
  send(peer_fd, junk, sizeof(junk));
  send(peer_fd, junk, 0);
  std::vector<uint8_t> big(70000);  // more than a datagram can carry: truncated
  send(peer_fd, big.data(), kMaxDatagramBytes);
  uint8_t d[128];
  DatagramHeader h;
  h.sender_id = 5;
  const uint8_t payload[5] = {1, 2, 3, 4, 5};
  int n = EncodeDatagram(h, "GOOD", payload, 5, d, sizeof(d));
  send(other_fd, d, n);  // right format, wrong address
  h.link_seq = 1;
  n = EncodeDatagram(h, "BAD", payload, 5, d, sizeof(d));
  send(peer_fd, d, n);  // not in from_peer
  h.link_seq = 2;
  n = EncodeDatagram(h, "GOOD", payload, 5, d, sizeof(d));
  send(peer_fd, d, n);

  ASSERT_TRUE(WaitFor([&] { return good.load() == 1; }));
  ASSERT_TRUE(WaitFor([&] { return node.Stats().rx_rejected_channel == 1; }));
  const bridge_stats_t s = node.Stats();
  EXPECT_EQ(s.rx_malformed, 3);  // junk, the empty datagram and the big one (bad magic)
  EXPECT_EQ(s.rx_foreign, 1);
  EXPECT_EQ(s.rx_messages, 1);
  EXPECT_EQ(s.rx_lost, 0);
  EXPECT_TRUE(s.link_up);
  close(peer_fd);
  close(other_fd);
}

}  // namespace
}  // namespace tp::bridge
