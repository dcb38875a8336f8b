// tp-tracking: receives ART DTrack datagrams and publishes the operator's and the platform's pose.
#include <spdlog/spdlog.h>

#include <optional>

#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "master/tracking/tracking_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tp-tracking: ART DTrack UDP receiver -> TRACKING_OPERATOR, TRACKING_PLATFORM, "
               "TRACKING_BODIES"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string config_path = "config/tracking.yaml";
  std::optional<int> udp_port;
  app.add_option("--config", config_path, "tracking configuration (YAML)");
  app.add_option("--udp-port", udp_port, "DTrack UDP port (overrides udp.port)")
      ->check(CLI::Range(1, 65535));
  return tp::RunMain(app, argc, argv, &options, [&] {
    const tp::ConfigNode root = tp::ConfigNode::LoadFile(config_path);
    tp::TrackingConfig config = tp::LoadTrackingConfig(root);
    root.CheckAllKeysUsed();
    config.loop.rt_priority = options.rt_priority;
    if (udp_port) config.port = *udp_port;

    auto bus = tp::MakeLcmBus(options.lcm_url);
    tp::UdpOptions udp;
    udp.bind_address = config.bind_address;
    udp.port = config.port;
    udp.multicast_group = config.multicast_group;
    udp.multicast_interface = config.multicast_interface;
    udp.bind_hint = "is another tp-tracking running? choose another udp.port";
    tp::UdpSocket socket(udp);
    tp::TrackingNode node(*bus, config, tp::MonotonicSeconds(), options.estop);
    spdlog::info("tp-tracking: DTrack on {}:{}{}, {} bodies, output {} Hz on {}",
                 config.multicast_group.empty() ? config.bind_address : config.multicast_group,
                 socket.port(), config.multicast_group.empty() ? "" : " (multicast)",
                 config.bodies.size(), config.output_rate_hz, bus->url());
    tp::LoopConfig loop_config = config.loop;
    loop_config.dispatch = bus.get();  // the loop thread dispatches the bus: no bus thread
    loop_config.phase_s = tp::LoopPhaseSeconds(options, loop_config.period_s);
    tp::PeriodicLoop loop(loop_config);
    loop.Run([&](const tp::LoopTick& tick) {
      node.Drain(socket, tick.now_s);
      node.Publish(tick.now_s, &loop);
      return true;
    });
    node.Shutdown(tp::MonotonicSeconds(), &loop);
    spdlog::info("tp-tracking: stopped after {} datagrams ({} rejected)",
                 node.receiver().counters().datagrams, node.receiver().counters().RejectedTotal());
    return 0;
  });
}
