// tp-bridge --config FILE: forwards chosen LCM channels between this LCM network and a peer bridge
// over UDP unicast (for links that do not carry multicast). See docs/two_sites.md.
#include <spdlog/spdlog.h>

#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "tools/bridge/bridge_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Forwards chosen LCM channels to a peer tp-bridge over UDP unicast and back"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::string config_file, peer, listen, name, key, peer_key;
  bool insecure = false;
  double delay_ms = -1, jitter_ms = -1, loss = -1;
  int64_t seed = -1;
  app.add_option("--config", config_file, "bridge config (config/bridge_master.yaml, ...)")
      ->required();
  app.add_option("--peer", peer, "peer bridge host:port (overrides `peer`)");
  app.add_option("--listen", listen, "[address:]port to receive on (overrides `listen`)");
  app.add_option("--name", name, "process name in TP_HEARTBEAT (overrides `name`)");
  app.add_option("--key", key, "this site's private key file (overrides security.private_key)");
  app.add_option("--peer-key", peer_key, "the other site's public key, 64 hex digits "
                 "(overrides security.peer_public_key)");
  app.add_flag("--insecure", insecure, "no authentication or encryption (trusted test networks only)");
  app.add_option("--delay-ms", delay_ms, "link emulation: added one-way delay [ms]")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--jitter-ms", jitter_ms, "link emulation: delay jitter, uniform +- [ms]")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--loss", loss, "link emulation: datagram loss probability 0..1")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "link emulation: random seed")->check(CLI::NonNegativeNumber);
  return tp::RunMain(app, argc, argv, &common, [&] {
    const tp::ConfigNode root = tp::ConfigNode::LoadFile(config_file);
    tp::bridge::BridgeConfig config = tp::bridge::LoadBridgeConfig(root);
    const tp::ConfigNode flags = tp::ConfigNode::Empty("command line");
    if (!peer.empty()) {
      tp::bridge::ParseHostPort(flags, "--peer", peer, "", &config.peer_host, &config.peer_port);
    }
    if (!listen.empty()) {
      tp::bridge::ParseHostPort(flags, "--listen", listen, config.listen_address,
                                &config.listen_address, &config.listen_port, true);
    }
    if (!name.empty()) config.name = name;
    if (!key.empty()) config.security.private_key = key;
    if (!peer_key.empty()) config.security.peer_public_key = peer_key;
    if (insecure) config.security.insecure = true;
    if (delay_ms >= 0) config.emulation.delay_ms = delay_ms;
    if (jitter_ms >= 0) config.emulation.jitter_ms = jitter_ms;
    if (loss >= 0) config.emulation.loss = loss;
    if (seed >= 0) config.emulation.seed = static_cast<uint64_t>(seed);
    tp::bridge::ValidateBridgeConfig(config, config_file);
    // --lcm-url beats the config's local_url, which beats $TP_LCM_URL / the default.
    const std::string url =
        app.count("--lcm-url") || config.local_url.empty() ? common.lcm_url : config.local_url;
    auto bus = tp::MakeLcmBus(url);
    tp::bridge::BridgeNode node(config, *bus, common.estop);
    return node.Run();
  });
}
