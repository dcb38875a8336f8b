// tp-master-sim: the operator side's physical world (operator, ViSHaRD7 arms, wheel modules,
// tracker) in real time at 1 kHz.
#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>

#include "common/config/config.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/udp.hpp"
#include "master/master_sim/master_sim.hpp"

namespace {

// The command line beyond the common options.
struct Args {
  std::string config_path = "config/master_sim.yaml";
  std::string scenario_path;
  std::string style;
  std::optional<int> dtrack_port;
  std::optional<uint32_t> seed;
  bool exit_when_done = false;
  double max_duration_s = 0;
};

void AddArgs(CLI::App& app, Args* a) {
  app.add_option("--config", a->config_path, "simulation configuration (YAML)");
  app.add_option("--scenario", a->scenario_path, "a scenario name in config/scenarios/ or a file")->required();
  app.add_option("--style", a->style, "walking style preset (overrides config and scenario)")
      ->check(CLI::IsMember({"nominal", "unexperienced", "experienced"}));
  app.add_option("--dtrack-port", a->dtrack_port, "UDP port of tp-tracking (overrides tracker.port)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--seed", a->seed, "random seed (overrides seed)");
  app.add_flag("--exit-when-done", a->exit_when_done, "exit once the scenario is over");
  app.add_option("--max-duration", a->max_duration_s,
                 "give up (exit) when the scenario is not over after this many simulated seconds "
                 "(0: never)")
      ->check(CLI::Range(0.0, 1e6));
}

tp::LoopConfig MakeLoopConfig(const tp::CommonOptions& options, double rate_hz, tp::Bus* bus) {
  tp::LoopConfig loop_config;
  loop_config.period_s = 1.0 / rate_hz;
  loop_config.rt_priority = options.rt_priority;
  loop_config.max_consecutive_overruns = options.max_overruns;
  loop_config.dispatch = bus;  // the loop thread dispatches the bus: no bus thread
  loop_config.phase_s = tp::LoopPhaseSeconds(options, loop_config.period_s);
  return loop_config;
}

// Whether the loop goes on after this cycle: not when the scenario is over and --exit-when-done,
// nor past --max-duration. Announces the end once (*announced_done).
bool KeepRunning(const tp::MasterSim& sim, const Args& args, bool* announced_done) {
  if (args.max_duration_s > 0 && sim.time() > args.max_duration_s) {
    // The operator could not finish (e.g. waits for handles held back by a dropped object):
    // end the run instead of waiting forever; the session's report tells what happened.
    spdlog::warn("tp-master-sim: scenario not finished after {:.0f} s ({:.2f} of {:.2f} m walked): "
                 "giving up", args.max_duration_s, sim.operator_model().walker().distance(),
                 sim.operator_model().plan().length());
    return false;
  }
  if (sim.finished() && !*announced_done) {
    *announced_done = true;
    spdlog::info("tp-master-sim: scenario done at t = {:.2f} s, {:.2f} m walked",
                 sim.time(), sim.operator_model().walker().distance());
    if (args.exit_when_done) return false;
  }
  return true;
}

int Run(const tp::CommonOptions& options, const Args& args) {
  const tp::Scenario scenario = tp::LoadScenarioFile(tp::ResolveNamedFile(args.scenario_path, "scenarios"));
  const tp::ConfigNode root = tp::ConfigNode::LoadFile(args.config_path);
  tp::MasterSimConfig config = tp::LoadMasterSimConfig(root, scenario, args.style);
  if (args.dtrack_port) config.tracker.port = *args.dtrack_port;
  if (args.seed) config.seed = *args.seed;

  auto bus = tp::MakeLcmBus(options.lcm_url);
  tp::UdpOptions udp;
  udp.bind = false;
  udp.multicast_ttl = config.tracker.multicast_ttl;
  tp::UdpSocket dtrack(udp);
  const tp::UdpEndpoint tracker = tp::ResolveUdp(config.tracker.host, config.tracker.port, "tracker.host");
  const double midnight = std::fmod(static_cast<double>(tp::NowUtime()) * 1e-6, 86400.0);
  tp::MasterSim sim(*bus, config, scenario, midnight,
                    [&](const char* d, size_t n) { return dtrack.SendTo(tracker, d, n); }, options.estop);
  spdlog::info("tp-master-sim: scenario '{}' ({:.2f} m walked path, style {}), DTrack to {}:{}, "
               "{} Hz on {}",
               scenario.name, sim.operator_model().plan().length(), config.style,
               config.tracker.host, config.tracker.port, config.rate_hz, bus->url());

  tp::PeriodicLoop loop(MakeLoopConfig(options, config.rate_hz, bus.get()));
  const double dt = 1.0 / config.rate_hz;
  // Physics in fixed steps that follow the wall clock; a stall is not caught up beyond
  // max_catch_up_steps (the simulation then runs late, and says so). The steps are due at the
  // loop's slots, from the first one.
  tp::FixedStepClock clock(dt, config.max_catch_up_steps);
  bool announced_done = false;
  loop.Run([&](const tp::LoopTick& tick) {
    for (int i = clock.Take(tick); i > 0; --i) sim.Step(dt);
    sim.Heartbeat(tick.now_s, &loop, clock.behind());
    return KeepRunning(sim, args, &announced_done);
  });
  sim.Shutdown(tp::MonotonicSeconds(), &loop);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tp-master-sim: simulated operator, haptic arms, wheel modules and DTrack tracker"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  Args args;
  AddArgs(app, &args);
  return tp::RunMain(app, argc, argv, &options, [&] { return Run(options, args); });
}
