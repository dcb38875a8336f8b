// tp-remote-sim: the remote mobile teleoperator (the robot config/remote_sim.yaml's `backend`
// names in kRemoteBackends: the Bullet simulation or the kinematic robot), stepped at its period
// behind RemoteNode's safety; at SIGINT/SIGTERM a controlled stop, then the node deactivates.
#include <cmath>

#include <spdlog/spdlog.h>

#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "teleoperator/remote_app/backends.hpp"

namespace {

// The node stepped at its robot's period over the wall clock (scaled by `speed` > 0) until stopped
// or `done`; returns the loop's statistics for the last heartbeat.
template <typename Done>
tp::LoopStats RunInRealTime(tp::remote::RemoteNode& node, tp::Bus& bus, const tp::remote::RemoteNodeConfig& nc,
                            const tp::CommonOptions& options, double period_s, double speed, Done done) {
  tp::LoopConfig lc;
  lc.period_s = period_s / speed;
  lc.rt_priority = options.rt_priority;
  lc.max_consecutive_overruns = options.max_overruns;
  lc.lock_memory = options.rt_priority > 0;
  lc.dispatch = &bus;  // the loop thread dispatches the bus before its steps: no bus thread
  lc.phase_s = tp::LoopPhaseSeconds(options, lc.period_s);
  tp::PeriodicLoop loop(lc);
  // Physics in fixed steps that follow the wall clock: a late wake-up runs the missed steps, at
  // most loop.max_catch_up_steps per cycle; up to loop.catch_up_backlog_s of a longer stall stays
  // owed for the next cycles, the rest is not caught up (the simulation then runs late, and says
  // so at the end). The steps are due at the loop's slots.
  const int backlog = static_cast<int>(std::lround(nc.catch_up_backlog_s / period_s));
  tp::FixedStepClock clock(lc.period_s, nc.max_catch_up_steps, backlog);
  // RecentStats, not Stats: computed every cycle the percentiles took a fifth of the CPU.
  loop.Run([&](const tp::LoopTick& tick) {
    node.Step(tick.now_s, loop.RecentStats(), clock.Take(tick));
    return !done();
  });
  if (clock.behind() > 0) {
    spdlog::warn("tp-remote-sim: {} steps ({:.1f} s) behind real time were not caught up "
                 "(more than {} due at one wake-up and {:.3f} s owed)", clock.behind(),
                 clock.behind() * period_s, nc.max_catch_up_steps, backlog * period_s);
  }
  return loop.Stats();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tp-remote-sim: the remote mobile teleoperator (base, two 7-DOF arms, hands) and its "
               "world in Bullet; speaks the channels of a real robot driver"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string config_file;
  double speed = 1.0, duration = 0.0;
  app.add_option("--config", config_file, "configuration file (config/remote_sim.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--speed", speed,
                 "simulated seconds per wall-clock second (1: real time; 0: as fast as possible)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--duration", duration, "stop after this much simulated time [s] (0: run until stopped)")
      ->check(CLI::Range(0.0, 1e9));
  return tp::RunMain(app, argc, argv, &options, [&] {
    tp::remote::RemoteSetup setup = tp::remote::LoadRemoteSetup(config_file);
    auto bus = tp::MakeLcmBus(options.lcm_url);
    const double period_s = setup.robot->period_s();
    tp::remote::RemoteNode node(*bus, setup.node, std::move(setup.robot), options.estop);
    spdlog::info("tp-remote-sim: robot '{}', scene '{}' ({} objects), {} ms steps, speed {}", setup.node.backend,
                 setup.world.scene.name, setup.world.scene.objects.size(), period_s * 1e3, speed);
    tp::LoopStats stats;  // the loop's, for the last heartbeat
    auto done = [&] { return duration > 0 && node.robot().time() >= duration - 1e-9; };
    if (speed > 0) {
      stats = RunInRealTime(node, *bus, setup.node, options, period_s, speed, done);
    } else {
      while (!tp::StopRequested() && !done()) {
        bus->Handle(0);
        node.Step(tp::MonotonicSeconds());
      }
    }
    node.Shutdown(tp::MonotonicSeconds(), stats);
    spdlog::info("tp-remote-sim: stopped at t = {:.3f} s ({})", node.robot().time(), node.lifecycle().reason());
    return 0;
  });
}
