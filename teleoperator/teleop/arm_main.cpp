// tp-teleop-arm: one remote arm follows one haptic handle; its wrist wrench goes back (paper Fig. 1).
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
      "tp-teleop-arm: drives one remote arm to the operator's handle pose (HAPTIC_<S>_STATE -> "
      "REMOTE_<S>_ARM_COMMAND, inverse kinematics within the joint limits) and feeds the remote "
      "wrist wrench back (REMOTE_STATE -> REMOTE_<S>_WRENCH)"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string config_path, side_name;
  app.add_option("--side", side_name, "left or right")->required()->check(CLI::IsMember({"left", "right"}));
  app.add_option("--config", config_path, "config file (see config/teleop_arm.yaml)")
      ->check(CLI::ExistingFile);
  return tp::RunMain(app, argc, argv, &options, [&]() -> int {
    const tp::ConfigNode root =
        config_path.empty() ? tp::ConfigNode::Empty() : tp::ConfigNode::LoadFile(config_path);
    const tp::teleop::TeleopArmConfig config = tp::teleop::LoadTeleopArmConfig(root);
    const tp::remote::Side side = tp::remote::ParseSide(side_name);
    std::unique_ptr<tp::Bus> bus = tp::MakeLcmBus(options.lcm_url);
    tp::teleop::TeleopArmNode node(*bus, config, side, options.estop);
    // Input-clocked: subscribed after the node, so its subscribers have stored the sample when
    // the loop wakes (LCM calls a channel's handlers in subscription order).
    // The loop thread dispatches the bus, no bus thread: input-clocked, while it waits for an
    // input (LoopTrigger with a pump); timer-clocked, at each cycle (LoopConfig::dispatch).
    tp::LoopTrigger input_arrived(bus.get());
    if (config.clock == "input") {
      bus->Subscribe(tp::channels::HapticState(tp::remote::ChannelSide(side)) + "|" + tp::channels::kRemoteState,
                     [&](const std::string&, const void*, int, double) { input_arrived.Notify(); });
    }
    const tp::LoopStats loop_stats = tp::RunControlLoop(
        options, config.rate_hz,
        [&](const tp::LoopTick& tick, const tp::LoopStats& stats) { node.Step(tick.now_s, tick.dt_s, stats); },
        config.clock == "input" ? &input_arrived : nullptr, bus.get());
    node.Shutdown(tp::MonotonicSeconds(), loop_stats);
    spdlog::info("tp-teleop-arm-{}: stopped, remote arm told to hold", side_name);
    return 0;
  });
}
