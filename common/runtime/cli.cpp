#include "common/runtime/cli.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

#include <exception>
#include <stdexcept>

#include <fmt/format.h>

#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/loop.hpp"

namespace tp {

const char* Version() { return TP_VERSION; }

void AddCommonOptions(CLI::App& app, CommonOptions* o) {
  o->lcm_url = DefaultLcmUrl();
  app.set_version_flag("--version", std::string(app.get_name()) + " " + Version());
  app.add_option("--lcm-url", o->lcm_url, "LCM URL (default: $TP_LCM_URL or udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--log-level", o->log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--max-overruns", o->max_overruns,
                 "consecutive missed deadlines that make the control loop fault (default 10; a "
                 "simulation on a shared machine without real-time scheduling may need more)")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority 1..99 (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  app.add_option("--phase-us", o->phase_us,
                 "start the timer loop's cycles this many microseconds after whole multiples of its "
                 "period on the monotonic clock, so that processes on one host keep a fixed phase to "
                 "each other (default: cycles count from the start; input-clocked loops ignore it)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--estop-stations", o->estop.stations,
                 "e-stop stations this process obeys: their releases and enables count, and the "
                 "silence of any of them stops it (default: operator; comma-separated)")
      ->delimiter(',');
  app.add_option("--estop-timeout-s", o->estop.timeout_s,
                 "a configured e-stop station silent for longer than this stops the process "
                 "(default 0.5 s)")
      ->check(CLI::Range(0.01, 10.0));
}

double LoopPhaseSeconds(const CommonOptions& options, double period_s) {
  if (options.phase_us < 0) return -1;
  const double phase_s = options.phase_us * 1e-6;
  if (!(phase_s < period_s)) {
    throw std::invalid_argument(fmt::format(
        "--phase-us {} is not less than the loop period ({} us); give a phase in [0, {})",
        options.phase_us, period_s * 1e6, period_s * 1e6));
  }
  return phase_s;
}

int RunMain(CLI::App& app, int argc, char** argv, CommonOptions* o,
            const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  spdlog::set_level(spdlog::level::from_str(o->log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  InstallStopSignalHandlers();
  try {
    return body();
  } catch (const ConfigError& e) {
    spdlog::error("config error: {}", e.what());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
  }
  return 1;
}

LoopStats RunControlLoop(const CommonOptions& options, double rate_hz,
                         const std::function<void(const LoopTick&, const LoopStats&)>& cycle,
                         LoopTrigger* trigger, Bus* dispatch) {
  LoopConfig config;
  config.period_s = 1.0 / rate_hz;
  config.rt_priority = options.rt_priority;
  config.lock_memory = options.rt_priority > 0;
  config.max_consecutive_overruns = options.max_overruns;
  config.trigger = trigger;
  config.dispatch = dispatch;
  config.phase_s = LoopPhaseSeconds(options, config.period_s);
  PeriodicLoop loop(config);
  loop.Run([&](const LoopTick& tick) {
    cycle(tick, loop.RecentStats());
    return true;
  });
  return loop.Stats();
}

}  // namespace tp
