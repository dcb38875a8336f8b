#include "tools/bridge/bridge_config.hpp"

#include <regex.h>

#include <stdexcept>

#include "common/runtime/node.hpp"
#include "tools/bridge/datagram.hpp"

namespace tp::bridge {

struct ChannelPattern::Compiled {
  regex_t re;
  bool ok = false;
  ~Compiled() {
    if (ok) regfree(&re);
  }
};

ChannelPattern::ChannelPattern(const std::string& regex) : regex_(regex) {
  auto c = std::make_shared<Compiled>();
  // Anchored like LCM does it ("^(...)$"), so a pattern matches whole channel names only.
  const std::string anchored = "^(" + regex + ")$";
  const int rc = regcomp(&c->re, anchored.c_str(), REG_EXTENDED | REG_NOSUB);
  if (rc != 0) {
    char msg[256];
    regerror(rc, &c->re, msg, sizeof(msg));
    throw std::invalid_argument(msg);
  }
  c->ok = true;
  compiled_ = std::move(c);
}

bool ChannelPattern::Matches(const std::string& channel) const {
  return regexec(&compiled_->re, channel.c_str(), 0, nullptr, 0) == 0;
}

void ParseHostPort(const ConfigNode& node, const std::string& key, const std::string& text,
                   const std::string& default_host, std::string* host, int* port, bool host_optional) {
  const auto colon = text.rfind(':');
  std::string h = colon == std::string::npos ? "" : text.substr(0, colon);
  const std::string p = colon == std::string::npos ? text : text.substr(colon + 1);
  if (h.empty()) h = default_host;
  if (h.empty() && !host_optional) node.Fail(key, "value '" + text + "' is not host:port (e.g. 10.77.0.2:17667)");
  size_t pos = 0;
  int v = 0;
  try {
    v = std::stoi(p, &pos);
  } catch (const std::exception&) {
    pos = std::string::npos;
  }
  if (pos != p.size() || p.empty() || v < 1 || v > 65535) {
    node.Fail(key, "value '" + text + "': port must be an integer in [1, 65535]");
  }
  *host = h;
  *port = v;
}

namespace {

ChannelPattern CompilePattern(const ConfigNode& node, const std::string& key,
                              const std::string& regex) {
  if (regex.empty()) node.Fail(key, "empty channel pattern");
  try {
    return ChannelPattern(regex);
  } catch (const std::invalid_argument& e) {
    node.Fail(key, "'" + regex + "' is not a POSIX extended regex: " + e.what());
  }
}

// One to_peer rule: its channel pattern, kind, and the rate limit (states) or copies (events).
ForwardRule LoadForwardRule(const ConfigNode& r) {
  ForwardRule rule;
  rule.channel = r.Require<std::string>("channel");
  const ChannelPattern pattern = CompilePattern(r, "channel", rule.channel);
  rule.kind = r.GetChoice("kind", "state", {"state", "event"}) == "event" ? RuleKind::kEvent
                                                                           : RuleKind::kState;
  if (rule.kind == RuleKind::kState) {
    rule.max_rate_hz = r.Get<double>("max_rate_hz", 0.0, {0, 100000});
    if (r.Has("copies")) r.Fail("copies", "only events are sent in copies (kind: event)");
    // Events such as TP_ESTOP must never be coalesced by a rate limit.
    if (pattern.Matches(channels::kEstop)) {
      r.Fail("channel", "'" + rule.channel + "' matches TP_ESTOP, which must not be a state "
                        "stream: put a rule {channel: TP_ESTOP, kind: event} before it");
    }
  } else {
    if (r.Has("max_rate_hz")) r.Fail("max_rate_hz", "events are never rate limited");
    rule.copies = r.Get<int>("copies", 1, {1, 5});
  }
  return rule;
}

// The link's timing and sizes, the emulated network and the security keys.
void LoadLinkSettings(const ConfigNode& root, BridgeConfig* c) {
  c->ping_rate_hz = root.Get<double>("ping_rate_hz", c->ping_rate_hz, {0.1, 1000});
  c->link_timeout_s = root.Get<double>("link_timeout_s", c->link_timeout_s, {0.01, 60});
  c->heartbeat_rate_hz = root.Get<double>("heartbeat_rate_hz", c->heartbeat_rate_hz, {1, 100});
  c->period_s = root.Get<double>("period_s", c->period_s, {0.0001, 0.02});
  c->echo_window_s = root.Get<double>("echo_window_s", c->echo_window_s, {0.01, 10});
  c->rate_window_s = root.Get<double>("rate_window_s", c->rate_window_s, {0.1, 60});
  c->max_datagram_bytes = root.Get<int>("max_datagram_bytes", c->max_datagram_bytes,
                                        {kHeaderBytes + kMaxChannelBytes + 64.0, kMaxDatagramBytes});
  const ConfigNode e = root.Child("emulation");
  c->emulation.delay_ms = e.Get<double>("delay_ms", 0.0, {0, 10000});
  c->emulation.jitter_ms = e.Get<double>("jitter_ms", 0.0, {0, 10000});
  c->emulation.loss = e.Get<double>("loss", 0.0, {0, 1});
  c->emulation.seed = static_cast<uint64_t>(e.Get<int64_t>("seed", 1, {0, 9.0e18}));
  const ConfigNode sec = root.Child("security");
  c->security.insecure = sec.Get<bool>("insecure", false);
  c->security.private_key = sec.Get<std::string>("private_key", "");
  c->security.peer_public_key = sec.Get<std::string>("peer_public_key", "");
  c->security.rekey_period_s = sec.Get<double>("rekey_period_s", c->security.rekey_period_s, {10, 86400});
  c->security.hello_period_s = sec.Get<double>("hello_period_s", c->security.hello_period_s, {0.05, 10});
}

}  // namespace

BridgeConfig LoadBridgeConfig(const ConfigNode& root) {
  BridgeConfig c;
  c.name = root.Get<std::string>("name", c.name);
  if (c.name.empty() || c.name.size() > 64) root.Fail("name", "must be 1..64 characters");
  c.local_url = root.Get<std::string>("local_url", c.local_url);
  if (root.Has("listen")) {
    ParseHostPort(root, "listen", root.Get<std::string>("listen", ""), c.listen_address,
                  &c.listen_address, &c.listen_port, /*host_optional=*/true);
  }
  ParseHostPort(root, "peer", root.Require<std::string>("peer"), "", &c.peer_host, &c.peer_port);
  for (const ConfigNode& r : root.Children("to_peer")) c.to_peer.push_back(LoadForwardRule(r));
  for (const ConfigNode& r : root.Children("from_peer")) {
    const std::string regex = r.Require<std::string>("channel");
    CompilePattern(r, "channel", regex);
    c.from_peer.push_back(regex);
  }
  if (c.to_peer.empty() && c.from_peer.empty()) {
    root.Fail("to_peer", "neither to_peer nor from_peer lists a channel: nothing to forward");
  }
  LoadLinkSettings(root, &c);
  root.CheckAllKeysUsed();
  ValidateBridgeConfig(c, root.file());
  return c;
}

void ValidateBridgeConfig(const BridgeConfig& c, const std::string& origin) {
  auto fail = [&](const std::string& what) { throw ConfigError(origin + ": " + what); };
  if (c.link_timeout_s * c.ping_rate_hz < 2) {
    fail("link_timeout_s must cover at least two pings (link_timeout_s * ping_rate_hz >= 2)");
  }
  if (c.emulation.loss < 0 || c.emulation.loss > 1) fail("emulation.loss must be in [0, 1]");
  if (c.emulation.delay_ms < 0 || c.emulation.jitter_ms < 0) {
    fail("emulation delay_ms and jitter_ms must be >= 0");
  }

}

}  // namespace tp::bridge
