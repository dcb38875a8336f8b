// tp-platform: follows the operator with the mobile platform (paper sections 4.2-4.4).
#include <spdlog/spdlog.h>

#include <memory>

#include "common/can/can_bus.hpp"
#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "master/platform/platform_config.hpp"
#include "master/platform/platform_node.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "tp-platform: positions the mobile platform so that both haptic arms stay near their best "
      "manipulability (eq. 17-22, Fig. 10), drives the four wheel modules over CAN (eq. 11) and "
      "publishes PLATFORM_STATE and PLATFORM_TARGET"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string config_path;
  app.add_option("--config", config_path, "platform config file (default: built-in defaults, "
                                          "see config/platform.yaml)")
      ->check(CLI::ExistingFile);
  std::string strategy;
  app.add_option("--strategy", strategy, "overrides the config's strategy")
      ->check(CLI::IsMember({"manipulability", "arm_workspace"}));
  return tp::RunMain(app, argc, argv, &options, [&]() -> int {
    const tp::ConfigNode root =
        config_path.empty() ? tp::ConfigNode::Empty() : tp::ConfigNode::LoadFile(config_path);
    tp::PlatformNodeConfig config = tp::LoadPlatformNodeConfig(root);
    if (!strategy.empty())
      config.cycle.strategy =
          strategy == "arm_workspace" ? tp::Strategy::kArmWorkspace : tp::Strategy::kManipulability;
    std::unique_ptr<tp::Bus> bus = tp::MakeLcmBus(options.lcm_url);
    std::unique_ptr<tp::CanBus> can =
        tp::MakeControllerCanBus(config.can_backend, config.can_interface, *bus);
    tp::PlatformNode node(*bus, *can, config, options.estop);
    spdlog::info("tp-platform: {} Hz, CAN {}, strategy {}", config.rate_hz, can->name(),
                 config.cycle.strategy == tp::Strategy::kArmWorkspace ? "arm_workspace"
                                                                       : "manipulability");
    // The loop thread dispatches the bus (CAN replies included) at each cycle: no bus thread
    // (LoopConfig::dispatch).
    const tp::LoopStats loop_stats = tp::RunControlLoop(
        options, config.rate_hz,
        [&](const tp::LoopTick& tick, const tp::LoopStats& stats) { node.Step(tick.now_s, tick.dt_s, stats); },
        nullptr, bus.get());
    node.Shutdown(tp::MonotonicSeconds(), loop_stats);
    const tp::CanBusCounters cc = can->counters();
    spdlog::info("tp-platform: CAN {}: {} frames sent, {} refused, {} received, {} rejected, {} lost",
                 can->name(), cc.sent, cc.send_failed, cc.received, cc.rx_rejected, cc.rx_lost);
    spdlog::info("tp-platform: stopped ({})", node.status().empty() ? "running" : node.status());
    return 0;
  });
}
