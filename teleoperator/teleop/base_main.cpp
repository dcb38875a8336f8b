// tp-teleop-base: the remote base mirrors the operator platform's pose (paper Fig. 1).
#include <spdlog/spdlog.h>

#include <memory>

#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "teleoperator/teleop/teleop.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "tp-teleop-base: makes the remote base mirror the operator platform (PLATFORM_STATE -> "
      "REMOTE_BASE_COMMAND: feed-forward velocity plus pose error, within the base limits)"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string config_path;
  app.add_option("--config", config_path, "config file (see config/teleop_base.yaml)")
      ->check(CLI::ExistingFile);
  return tp::RunMain(app, argc, argv, &options, [&]() -> int {
    const tp::ConfigNode root =
        config_path.empty() ? tp::ConfigNode::Empty() : tp::ConfigNode::LoadFile(config_path);
    const tp::teleop::TeleopBaseConfig config = tp::teleop::LoadTeleopBaseConfig(root);
    std::unique_ptr<tp::Bus> bus = tp::MakeLcmBus(options.lcm_url);
    tp::teleop::TeleopBaseNode node(*bus, config, options.estop);
    // The loop thread dispatches the bus at each cycle (no bus thread: LoopConfig::dispatch).
    const tp::LoopStats loop_stats = tp::RunControlLoop(
        options, config.rate_hz,
        [&](const tp::LoopTick& tick, const tp::LoopStats& stats) { node.Step(tick.now_s, tick.dt_s, stats); },
        nullptr, bus.get());
    node.Shutdown(tp::MonotonicSeconds(), loop_stats);
    spdlog::info("tp-teleop-base: stopped, remote base told to stop");
    return 0;
  });
}
