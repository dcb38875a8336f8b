// Bridge configuration: the shipped configs route exactly the channels of docs/two_sites.md, and
// every bad value is an error naming the key.
#include "tools/bridge/bridge_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "common/runtime/node.hpp"

namespace tp::bridge {
namespace {

using ::testing::HasSubstr;

// Set by the project's test main (common/testing).
std::string Root() { return std::getenv("TP_ROOT"); }

// Every channel of ARCHITECTURE.md, both sites.
std::vector<std::string> AllChannels() {
  std::vector<std::string> all = {
      channels::kHeartbeat,        channels::kEstop,           channels::kPlatformState,
      channels::kPlatformTarget,   channels::kTrackingOperator, channels::kTrackingPlatform,
      channels::kTrackingBodies,   channels::kCanTx,           channels::kCanRx,
      channels::kRemoteState,      channels::kRemoteBaseCommand, "TP_BRIDGE_STATS"};
  for (const std::string side : {"LEFT", "RIGHT"}) {
    for (const auto& c : {channels::HapticSensor(side), channels::HapticCommand(side),
                          channels::HapticState(side), channels::RemoteWrench(side),
                          channels::RemoteArmCommand(side)}) {
      all.push_back(c);
    }
  }
  return all;
}

std::vector<std::string> Forwarded(const BridgeConfig& c) {
  std::vector<std::string> out;
  for (const auto& ch : AllChannels()) {
    for (const auto& r : c.to_peer) {
      if (ChannelPattern(r.channel).Matches(ch)) {
        out.push_back(ch);
        break;
      }
    }
  }
  return out;
}

std::vector<std::string> Accepted(const BridgeConfig& c) {
  std::vector<std::string> out;
  for (const auto& ch : AllChannels()) {
    for (const auto& r : c.from_peer) {
      if (ChannelPattern(r).Matches(ch)) {
        out.push_back(ch);
        break;
      }
    }
  }
  return out;
}

TEST(BridgeConfigTest, ShippedConfigsForwardTheDocumentedChannels) {
  const BridgeConfig m = LoadBridgeConfig(ConfigNode::LoadFile(Root() + "/config/bridge_master.yaml"));
  const BridgeConfig t =
      LoadBridgeConfig(ConfigNode::LoadFile(Root() + "/config/bridge_teleoperator.yaml"));
  using ::testing::UnorderedElementsAre;
  // operator -> robot
  EXPECT_THAT(Forwarded(m), UnorderedElementsAre("TP_HEARTBEAT", "TP_ESTOP", "PLATFORM_STATE",
                                                 "HAPTIC_LEFT_STATE", "HAPTIC_RIGHT_STATE"));
  EXPECT_EQ(Accepted(t), Forwarded(m));
  // robot -> operator
  EXPECT_THAT(Forwarded(t), UnorderedElementsAre("TP_HEARTBEAT", "TP_ESTOP", "REMOTE_STATE",
                                                 "REMOTE_LEFT_WRENCH", "REMOTE_RIGHT_WRENCH"));
  EXPECT_EQ(Accepted(m), Forwarded(t));
  // Each side's peer is the other's listen port; TP_ESTOP is an event on both.
  EXPECT_EQ(m.peer_port, t.listen_port);
  EXPECT_EQ(t.peer_port, m.listen_port);
  for (const BridgeConfig* c : {&m, &t}) {
    EXPECT_EQ(c->to_peer.front().channel, "TP_ESTOP");
    EXPECT_EQ(c->to_peer.front().kind, RuleKind::kEvent);
    EXPECT_FALSE(c->emulation.enabled());
  }
}

TEST(BridgeConfigTest, ReadsEveryKey) {
  const BridgeConfig c = LoadBridgeConfig(ConfigNode::LoadString(R"(
name: b1
local_url: "udpm://239.255.76.67:7811?ttl=0"
listen: "127.0.0.1:7812"
peer: "localhost:7813"
to_peer:
  - {channel: "A_.*", max_rate_hz: 50}
  - {channel: "EV", kind: event, copies: 2}
from_peer: [{channel: "B"}]
ping_rate_hz: 20
link_timeout_s: 0.5
heartbeat_rate_hz: 5
period_s: 0.002
echo_window_s: 2
rate_window_s: 0.5
max_datagram_bytes: 2000
emulation: {delay_ms: 50, jitter_ms: 5, loss: 0.1, seed: 9}
)", "t.yaml"));
  EXPECT_EQ(c.name, "b1");
  EXPECT_EQ(c.listen_address, "127.0.0.1");
  EXPECT_EQ(c.listen_port, 7812);
  EXPECT_EQ(c.peer_host, "localhost");
  EXPECT_EQ(c.peer_port, 7813);
  ASSERT_EQ(c.to_peer.size(), 2u);
  EXPECT_EQ(c.to_peer[0].max_rate_hz, 50);
  EXPECT_EQ(c.to_peer[1].kind, RuleKind::kEvent);
  EXPECT_EQ(c.to_peer[1].copies, 2);
  EXPECT_EQ(c.from_peer, std::vector<std::string>{"B"});
  EXPECT_EQ(c.max_datagram_bytes, 2000);
  EXPECT_EQ(c.emulation.seed, 9u);
  EXPECT_DOUBLE_EQ(c.emulation.loss, 0.1);
  EXPECT_TRUE(c.emulation.enabled());
}

TEST(BridgeConfigTest, ListenTakesABarePort) {
  const BridgeConfig c = LoadBridgeConfig(
      ConfigNode::LoadString("listen: 9000\npeer: 'h:1'\nfrom_peer: [{channel: X}]\n"));
  EXPECT_EQ(c.listen_address, "");  // the interface that routes to the peer, not every interface
  EXPECT_EQ(c.listen_port, 9000);
}

void ExpectError(const std::string& yaml, const std::string& what) {
  try {
    LoadBridgeConfig(ConfigNode::LoadString(yaml, "bad.yaml"));
    ADD_FAILURE() << "accepted: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.yaml")) << yaml;
    EXPECT_THAT(e.what(), HasSubstr(what)) << yaml;
  }
}

TEST(BridgeConfigTest, RejectsBadValuesNamingTheKey) {
  const std::string ok = "peer: 'h:1'\n";
  const std::string fwd = "from_peer: [{channel: X}]\n";
  ExpectError(fwd, "'peer': required key is missing");
  ExpectError("peer: 'nohostport'\n" + fwd, "'peer'");
  ExpectError("peer: ':80'\n" + fwd, "'peer'");
  ExpectError("peer: 'h:70000'\n" + fwd, "port must be an integer");
  ExpectError("peer: 'h:8x'\n" + fwd, "port must be an integer");
  ExpectError(ok + "listen: 0\n" + fwd, "'listen'");
  ExpectError(ok, "nothing to forward");
  ExpectError(ok + fwd + "colour: red\n", "unknown key(s) 'colour'");
  ExpectError(ok + "to_peer: [{channel: X, rate: 5}]\n", "to_peer[0].rate");
  ExpectError(ok + "to_peer: [{channel: 'A(('}]\n", "not a POSIX extended regex");
  ExpectError(ok + "from_peer: [{channel: ''}]\n", "empty channel pattern");
  ExpectError(ok + "to_peer: [{channel: X, kind: stream}]\n", "not one of: state, event");
  ExpectError(ok + "to_peer: [{channel: 'TP_.*', max_rate_hz: 10}]\n", "matches TP_ESTOP");
  ExpectError(ok + "to_peer: [{channel: '.*'}]\n", "matches TP_ESTOP");
  ExpectError(ok + "to_peer: [{channel: X, kind: event, max_rate_hz: 10}]\n", "never rate limited");
  ExpectError(ok + "to_peer: [{channel: X, copies: 2}]\n", "only events");
  ExpectError(ok + "to_peer: [{channel: X, kind: event, copies: 9}]\n", "out of range");
  ExpectError(ok + "to_peer: [{channel: X, max_rate_hz: -1}]\n", "out of range");
  ExpectError(ok + fwd + "emulation: {loss: 1.5}\n", "'emulation.loss'");
  ExpectError(ok + fwd + "emulation: {delay_ms: -1}\n", "'emulation.delay_ms'");
  ExpectError(ok + fwd + "emulation: {jitter: 3}\n", "'emulation.jitter'");
  ExpectError(ok + fwd + "period_s: 0.5\n", "'period_s'");
  ExpectError(ok + fwd + "max_datagram_bytes: 70000\n", "'max_datagram_bytes'");
  ExpectError(ok + fwd + "ping_rate_hz: 1\nlink_timeout_s: 1\n", "at least two pings");
}

TEST(ChannelPatternTest, MatchesWholeNamesLikeLcm) {
  const ChannelPattern p("HAPTIC_(LEFT|RIGHT)_STATE");
  EXPECT_TRUE(p.Matches("HAPTIC_LEFT_STATE"));
  EXPECT_TRUE(p.Matches("HAPTIC_RIGHT_STATE"));
  EXPECT_FALSE(p.Matches("HAPTIC_LEFT_STATE2"));
  EXPECT_FALSE(p.Matches("XHAPTIC_LEFT_STATE"));
  // An alternation at the top level is still anchored on both sides.
  const ChannelPattern q("A|B");
  EXPECT_TRUE(q.Matches("A"));
  EXPECT_FALSE(q.Matches("AB"));
  EXPECT_FALSE(q.Matches("XB"));
}

}  // namespace
}  // namespace tp::bridge
