// tp-test-arm-sim: test-only stand-in for tp-master-sim's arm part. It runs the same ArmSim library
// at 1 kHz on the device channels: HAPTIC_<S>_COMMAND in, HAPTIC_<S>_SENSOR out. It also publishes a
// static PLATFORM_STATE (--platform x,y,psi) at 200 Hz and takes the operator's hand wrench from
// TEST_HAPTIC_<S>_HAND_WRENCH (wrench_t, force/torque in W; valid = false releases the handle).
#include <spdlog/spdlog.h>

#include "common/geometry/geometry.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "master/arm_sim/arm_sim.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/wrench_t.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tp-test-arm-sim: ArmSim on the HAPTIC_<S>_* channels (test helper)", "tp-test-arm-sim"};
  tp::CommonOptions common;
  std::string side = "left", config_path;
  std::vector<double> platform{0, 0, 0};
  uint32_t seed = 1;
  app.add_option("--side", side)->check(CLI::IsMember({"left", "right"}));
  app.add_option("--config", config_path, "haptic arm YAML (model and mounting)");
  app.add_option("--platform", platform, "static platform pose x,y,psi [m, m, rad]")
      ->expected(3)->delimiter(',');
  app.add_option("--seed", seed);
  tp::AddCommonOptions(app, &common);
  return tp::RunMain(app, argc, argv, &common, [&]() -> int {
    const tp::ConfigNode root =
        config_path.empty() ? tp::ConfigNode::Empty() : tp::ConfigNode::LoadFile(config_path);
    const tp::HapticArmConfig cfg = tp::LoadHapticArmConfig(root, side);
    root.CheckAllKeysUsed();
    auto bus = tp::MakeLcmBus(common.lcm_url);
    const std::string S = cfg.SideUpper();
    tp::Subscriber<tp::haptic_command_t> command(*bus, tp::channels::HapticCommand(S));
    tp::Subscriber<tp::wrench_t> hand(*bus, "TEST_HAPTIC_" + S + "_HAND_WRENCH");
    tp::Publisher<tp::haptic_sensor_t> sensor(*bus, tp::channels::HapticSensor(S));
    tp::Publisher<tp::platform_state_t> platform_pub(*bus, tp::channels::kPlatformState);
    tp::BusThread bus_thread(*bus);

    tp::ArmSim sim(tp::ArmSimConfig{}, cfg.model, seed);
    const Eigen::Isometry3d X_WN =
        tp::PlanarPose(platform[0], platform[1], platform[2]) * cfg.mounting.X_PN();
    const Eigen::Matrix3d R_NW = X_WN.linear().transpose();
    tp::platform_state_t ps{};
    ps.x = platform[0];
    ps.y = platform[1];
    ps.psi = platform[2];
    tp::Sample<tp::haptic_command_t> cmd;
    tp::Sample<tp::wrench_t> w;
    int64_t last_cmd_seq = -1;
    tp::haptic_sensor_t msg{};
    tp::PeriodicLoop loop(tp::LoopConfig{});
    spdlog::info("tp-test-arm-sim {} on {}", side, bus->url());
    loop.Run([&](const tp::LoopTick& tick) {
      if (command.Get(&cmd) && cmd.msg.seq != last_cmd_seq) {
        last_cmd_seq = cmd.msg.seq;
        sim.ApplyCommand(cmd.msg);
      }
      Eigen::Vector3d f = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
      if (hand.Get(&w) && w.msg.valid) {
        f = R_NW * Eigen::Vector3d(w.msg.force[0], w.msg.force[1], w.msg.force[2]);
        tau = R_NW * Eigen::Vector3d(w.msg.torque[0], w.msg.torque[1], w.msg.torque[2]);
      }
      sim.Step(tick.dt_s, f, tau);
      sim.FillSensor(&msg);
      sensor.Publish(msg);
      if (tick.cycle % 5 == 0) platform_pub.Publish(ps);
      return true;
    });
    return 0;
  });
}
