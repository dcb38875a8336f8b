#pragma once
// Command line and main() conventions shared by every process.
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/runtime/estop.hpp"
#include "common/runtime/loop.hpp"

namespace tp {

// Common flags every process has.
struct CommonOptions {
  std::string lcm_url;        // --lcm-url, default DefaultLcmUrl()
  std::string log_level = "info";  // --log-level trace|debug|info|warn|error
  int rt_priority = 0;        // --rt-priority (0: no SCHED_FIFO)
  int max_overruns = 10;      // --max-overruns: consecutive missed deadlines that make a loop fault
  double phase_us = -1;       // --phase-us: slot phase of a timer loop (LoopConfig::phase_s); < 0: none
  EstopConfig estop;          // --estop-stations, --estop-timeout-s
};

// options.phase_us as LoopConfig::phase_s for a loop of period_s (-1 when not given). Throws
// std::invalid_argument, naming the flag, when the phase is not less than the period.
double LoopPhaseSeconds(const CommonOptions& options, double period_s);

// Adds --version, --lcm-url, --log-level, --max-overruns, --rt-priority, --phase-us,
// --estop-stations and --estop-timeout-s to `app`.
void AddCommonOptions(CLI::App& app, CommonOptions* options);

// Runs a process main: parses the command line with CLI11, sets up logging, calls `body`.
// Set-up exceptions (ConfigError, std::runtime_error) are printed as one line and give exit code 1.
int RunMain(CLI::App& app, int argc, char** argv, CommonOptions* options,
            const std::function<int()>& body);

// Runs a process' control loop at rate_hz until a stop signal (SIGINT/SIGTERM): SCHED_FIFO and
// locked memory when options.rt_priority > 0; `cycle` gets the tick and loop statistics refreshed
// at 20 Hz (for the heartbeat). With a trigger the loop is input-clocked (LoopConfig::trigger);
// with dispatch, a timer-clocked loop dispatches that bus at each cycle (LoopConfig::dispatch).
// Returns the final statistics.
LoopStats RunControlLoop(const CommonOptions& options, double rate_hz,
                         const std::function<void(const LoopTick&, const LoopStats&)>& cycle,
                         LoopTrigger* trigger = nullptr, Bus* dispatch = nullptr);

// Project version string.
const char* Version();

}  // namespace tp
