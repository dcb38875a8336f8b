// tp-haptic-arm --side left|right [--config FILE]: admittance control of one ViSHaRD7 arm at 1 kHz.
#include <spdlog/spdlog.h>

#include "common/config/config.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "master/haptic_arm/node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tp-haptic-arm: admittance control, inverse kinematics and manipulability of one "
               "ViSHaRD7 haptic arm (reads HAPTIC_<S>_SENSOR, PLATFORM_STATE, REMOTE_<S>_WRENCH; "
               "writes HAPTIC_<S>_COMMAND, HAPTIC_<S>_STATE, TP_HEARTBEAT)",
               "tp-haptic-arm"};
  tp::CommonOptions common;
  std::string side, config_path;
  app.add_option("--side", side, "which arm")->required()->check(CLI::IsMember({"left", "right"}));
  app.add_option("--config", config_path, "YAML configuration (default: built-in defaults, see "
                                          "config/haptic_arm.yaml)");
  tp::AddCommonOptions(app, &common);
  return tp::RunMain(app, argc, argv, &common, [&]() -> int {
    const tp::ConfigNode root =
        config_path.empty() ? tp::ConfigNode::Empty() : tp::ConfigNode::LoadFile(config_path);
    const tp::HapticArmConfig config = tp::LoadHapticArmConfig(root, side);
    root.CheckAllKeysUsed();
    auto bus = tp::MakeLcmBus(common.lcm_url);
    std::unique_ptr<tp::HapticDevice> device = tp::MakeHapticDevice(*bus, config);
    const std::string clock_channel = config.clock == "sensor" ? device->clock_channel() : "";
    tp::HapticArmNode node(*bus, config, std::move(device), common.estop);
    tp::LoopConfig loop_config;
    loop_config.period_s = config.period_s;
    loop_config.rt_priority = common.rt_priority;
    loop_config.max_consecutive_overruns = common.max_overruns;
    loop_config.lock_memory = common.rt_priority > 0;
    loop_config.phase_s = tp::LoopPhaseSeconds(common, loop_config.period_s);  // timer mode only
    // The loop thread dispatches the bus, no bus thread: sensor-clocked, while it waits for the
    // sample (LoopTrigger with a pump); timer-clocked, at each cycle (LoopConfig::dispatch).
    tp::LoopTrigger sensor_arrived(bus.get());  // subscribed after the device: its sample is stored first
    loop_config.dispatch = bus.get();
    if (!clock_channel.empty()) {  // sensor-clocked; a device off the bus runs on the timer
      bus->Subscribe(clock_channel,
                     [&](const std::string&, const void*, int, double) { sensor_arrived.Notify(); });
      loop_config.trigger = &sensor_arrived;
    }
    tp::PeriodicLoop loop(loop_config);
    spdlog::info("{}: r_opt = {:.4f} m, sigma_max = {:.3f} m/s, base at ({:.3f}, {:.3f}, {:.3f}) in P, "
                 "on {}, device {}, clocked by the {}", node.ProcessName(), config.optimum.r_opt,
                 config.optimum.sigma, config.mounting.p_PN_P.x(), config.mounting.p_PN_P.y(),
                 config.mounting.p_PN_P.z(), bus->url(), config.device_backend,
                 clock_channel.empty() ? "timer" : "sensor");
    loop.Run([&](const tp::LoopTick& tick) { return node.Cycle(tick.now_s, tick.dt_s, &loop); });
    node.Shutdown(tp::MonotonicSeconds(), loop.Stats());
    spdlog::info("{}: stopped, arm held", node.ProcessName());
    return 0;
  });
}
