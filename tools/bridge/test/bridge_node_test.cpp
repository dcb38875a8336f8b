// BridgeNode over real UDP on 127.0.0.1 with in-memory LCM networks on both ends: end-to-end
// forwarding with emulated delay and loss, heartbeat and statistics, hostile datagrams.
#include "tools/bridge/bridge_node.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "common/runtime/clock.hpp"
#include "common/runtime/udp.hpp"
#include "tp/wrench_t.hpp"

namespace tp::bridge {
namespace {

// Ports of the bridge range (DEVELOPING.md), one pair per test so ctest may run them in parallel.
constexpr int kPortA = 7826, kPortB = 7827, kPortLone = 7828, kPortFake = 7829;
constexpr int kPortMitmA = 7822, kPortMitmB = 7823, kPortTap = 7824;  // 7825: the refused start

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

UdpEndpoint Loopback(int port) { return {0x7f000001, static_cast<uint16_t>(port)}; }

// A plain socket of the test on 127.0.0.1:port (0: a free port).
UdpSocket LoopbackSocket(int port) {
  UdpOptions o;
  o.bind_address = "127.0.0.1";
  o.port = port;
  return UdpSocket(o);
}

BridgeConfig Config(const std::string& yaml) {
  return LoadBridgeConfig(ConfigNode::LoadString(yaml));
}

// Gives two bridge configs key pairs of their own (files in a folder of this process) and each
// the other's public key.
void PairKeys(BridgeConfig* a, BridgeConfig* b) {
  static int n = 0;
  const std::string dir = "/tmp/tp_bridge_node_test_keys_" + std::to_string(getpid()) + "_" + std::to_string(n++);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const SiteKeys ka = GenerateSiteKeys(), kb = GenerateSiteKeys();
  WriteSiteKeys(ka, dir + "/a.key");
  WriteSiteKeys(kb, dir + "/b.key");
  a->security.private_key = dir + "/a.key";
  a->security.peer_public_key = KeyToHex(kb.public_key);
  b->security.private_key = dir + "/b.key";
  b->security.peer_public_key = KeyToHex(ka.public_key);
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
  PairKeys(&ca, &cb);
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
  EXPECT_TRUE(sa.secure && sb.secure);
  EXPECT_FALSE(sa.flags & bridge_stats_t::FLAG_INSECURE);
  EXPECT_EQ(sb.rx_auth_failed + sb.rx_replayed + sb.rx_unknown_key, 0);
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
security: {insecure: true}
)"),
                  net);
  Running running(node);

  const UdpEndpoint to = Loopback(kPortLone);
  auto send = [&](UdpSocket& socket, const uint8_t* d, int n) { socket.SendTo(to, d, static_cast<size_t>(n)); };
  UdpSocket peer_fd = LoopbackSocket(kPortFake);
  UdpSocket other_fd = LoopbackSocket(0);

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
  EXPECT_FALSE(s.secure);
  EXPECT_TRUE(s.flags & bridge_stats_t::FLAG_INSECURE);
  ASSERT_TRUE(WaitFor([&] { auto h = hb.Get("lone"); return h && h->status.find("INSECURE") != std::string::npos; }));
}

TEST(BridgeNodeTest, RefusesToStartWithoutKeysUnlessInsecure) {
  MemoryBus net;
  const std::string yaml = "name: k\nlisten: \"127.0.0.1:7825\"\npeer: \"127.0.0.1:7829\"\nfrom_peer: [{channel: GOOD}]\n";
  try {
    BridgeNode node(Config(yaml), net);
    FAIL() << "a bridge started without keys";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--insecure"), std::string::npos) << e.what();
  }
}

// A man in the middle between two bridges: it relays their datagrams (so both see it as their
// peer, the strongest position an attacker on the path has), and replays, alters and forges
// datagrams to B. B republishes exactly the genuine messages, counts the rest, and the link stays up.
TEST(BridgeNodeTest, AManInTheMiddleGetsNothingPastTheAuthenticatedLink) {
  constexpr int kTap = kPortTap;
  MemoryBus net_a, net_b;
  BridgeConfig ca = Config("name: a\nlisten: \"127.0.0.1:7822\"\npeer: \"127.0.0.1:7824\"\n"
                           "to_peer: [{channel: CMD, kind: event}]\nfrom_peer: [{channel: NONE}]\n");
  BridgeConfig cb = Config("name: b\nlisten: \"127.0.0.1:7823\"\npeer: \"127.0.0.1:7824\"\n"
                           "to_peer: [{channel: NONE, kind: event}]\nfrom_peer: [{channel: CMD}]\n");
  PairKeys(&ca, &cb);
  std::atomic<int> republished{0};
  net_b.Subscribe("CMD", [&](const std::string&, const void*, int, double) { ++republished; });
  BridgeNode a(ca, net_a), b(cb, net_b);

  UdpSocket tap = LoopbackSocket(kTap);
  const UdpEndpoint to_a = Loopback(kPortMitmA), to_b = Loopback(kPortMitmB);
  std::mutex m;
  std::vector<std::vector<uint8_t>> from_a;  // what the tap saw A send
  std::atomic<bool> relay{true};
  std::thread tap_thread([&] {
    std::vector<uint8_t> buf(70000);
    while (relay.load()) {
      UdpEndpoint from;
      const long n = tap.Wait(0.05) ? tap.Receive(buf.data(), buf.size(), &from) : UdpSocket::kNothing;
      if (n <= 0) continue;
      const bool is_a = from.port == kPortMitmA;
      tap.SendTo(is_a ? to_b : to_a, buf.data(), static_cast<size_t>(n));
      if (is_a) {
        std::lock_guard<std::mutex> lock(m);
        from_a.emplace_back(buf.begin(), buf.begin() + n);
      }
    }
  });
  {
    Running run_a(a), run_b(b);
    ASSERT_TRUE(WaitFor([&] { return a.Stats().link_up && b.Stats().link_up; }));
    Publisher<wrench_t> cmd(net_a, "CMD");
    const int n = 50;
    for (int i = 0; i < n; ++i) {
      wrench_t w{};
      w.force[0] = i;
      cmd.Publish(w);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_TRUE(WaitFor([&] { return republished.load() == n; })) << republished.load();
    // The attack, from the tap (B's configured peer address): every captured datagram of A
    // replayed, each once more with one bit flipped, and a plain (unauthenticated) bridge
    // datagram carrying a command.
    std::vector<std::vector<uint8_t>> captured;
    {
      std::lock_guard<std::mutex> lock(m);
      captured = from_a;
    }
    int64_t altered = 0;
    for (auto d : captured) {
      tap.SendTo(to_b, d.data(), d.size());
      d[d.size() / 2] ^= 0x10;
      tap.SendTo(to_b, d.data(), d.size());
      ++altered;
    }
    uint8_t plain[128];
    DatagramHeader h;
    h.sender_id = 77;
    h.link_seq = 1u << 30;
    const uint8_t payload[5] = {1, 2, 3, 4, 5};
    const int pn = EncodeDatagram(h, "CMD", payload, 5, plain, sizeof(plain));
    tap.SendTo(to_b, plain, static_cast<size_t>(pn));
    ASSERT_TRUE(WaitFor([&] {
      const bridge_stats_t s = b.Stats();
      return s.rx_replayed + s.rx_auth_failed + s.rx_unknown_key >= 2 * static_cast<int64_t>(captured.size()) + 1;
    })) << b.Stats().rx_replayed << " " << b.Stats().rx_auth_failed;
    // Genuine traffic still flows after the attack.
    wrench_t w{};
    cmd.Publish(w);
    ASSERT_TRUE(WaitFor([&] { return republished.load() == n + 1; }));
    const bridge_stats_t s = b.Stats();
    EXPECT_EQ(republished.load(), n + 1) << "a replayed, altered or forged datagram was republished";
    // Every injected datagram was dropped and counted once (an altered copy of a datagram already
    // seen is dropped by the replay window before its tag is even checked).
    EXPECT_EQ(s.rx_replayed + s.rx_auth_failed + s.rx_unknown_key, 2 * static_cast<int64_t>(captured.size()) + 1);
    EXPECT_GE(s.rx_replayed, static_cast<int64_t>(captured.size()));
    EXPECT_GE(s.rx_auth_failed, 1);
    EXPECT_TRUE(s.link_up);
    EXPECT_EQ(s.rx_peer_restarts, 0) << "a forged sender id reset the peer's state";
    std::printf("[ measured ] man in the middle: %zu replays, %ld altered, 1 plain forgery -> replayed %ld, "
                "auth failed %ld, unknown key %ld; republished only the %d genuine\n",
                captured.size(), static_cast<long>(altered), static_cast<long>(s.rx_replayed),
                static_cast<long>(s.rx_auth_failed), static_cast<long>(s.rx_unknown_key), n + 1);
  }
  relay = false;
  tap_thread.join();
}

}  // namespace
}  // namespace tp::bridge

namespace tp::bridge {
namespace {

// Without an address, `listen` binds the interface the peer is routed through, not every one.
TEST(UdpLinkTest, AListenWithoutAnAddressBindsTheInterfaceTowardsThePeer) {
  UdpLink link("", 0, "127.0.0.1", 9);
  EXPECT_EQ(link.listen_address(), "127.0.0.1");
  EXPECT_GT(link.local_port(), 0);
}

}  // namespace
}  // namespace tp::bridge
