// two_sites_loop_remote: the robot side of the stand-in delay loop (see stand_in_loop.hpp).
// 1 kHz: the hand follows HAPTIC_LEFT_STATE (an ideal position-controlled arm), touches a wall of
// stiffness K and publishes the contact force on REMOTE_LEFT_WRENCH. Stale commands: the hand
// holds where it is. Runs until SIGTERM.
#include <cmath>

#include "common/runtime/cli.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "test/two_sites/stand_in_loop.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/wrench_t.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Remote side of the stand-in force-feedback loop"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  tp::two_sites::LoopModel m;
  double stale_s = 0.1;
  app.add_option("--stiffness", m.wall_stiffness_N_m, "wall stiffness [N/m]")->check(CLI::Range(1.0, 1e6));
  app.add_option("--wall-x", m.wall_x_m, "wall surface position [m]");
  return tp::RunMain(app, argc, argv, &common, [&] {
    auto bus = tp::MakeLcmBus(common.lcm_url);
    tp::Subscriber<tp::haptic_state_t> command(
        *bus, tp::channels::HapticState("LEFT"), [](const tp::haptic_state_t& s) -> std::string {
          if (!tp::AllFinite(s.p_WE_W)) return "non-finite position";
          if (std::abs(s.p_WE_W[0]) > 10) return "position out of range";
          return "";
        });
    tp::Publisher<tp::wrench_t> wrench_pub(*bus, tp::channels::RemoteWrench("LEFT"));
    tp::BusThread bus_thread(*bus);
    tp::LoopConfig lc;
    lc.period_s = 0.001;
    lc.max_consecutive_overruns = 1 << 30;
    tp::PeriodicLoop loop(lc);
    double x_hand = m.wall_x_m - 0.1;  // in free space until the first command
    tp::wrench_t w{};
    w.valid = true;
    loop.Run([&](const tp::LoopTick& tick) {
      tp::Sample<tp::haptic_state_t> cmd;
      if (command.Get(&cmd) && cmd.Age(tick.now_s) <= stale_s) x_hand = cmd.msg.p_WE_W[0];
      w.force[0] = tp::two_sites::WallForce(m, x_hand);
      wrench_pub.Publish(w);
      return true;
    });
    return 0;
  });
}
