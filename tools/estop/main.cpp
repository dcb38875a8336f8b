// tp-estop: the e-stop station and its commands.
//   tp-estop station --name operator       the station process (publishes its state on TP_ESTOP)
//   tp-estop [engage] [--reason TEXT]      stops everything (anyone may), and engages the station
//   tp-estop release | enable | status     commands to the local station (its user or root only)
//   tp-estop reset-faults [--process P]    clears latched hardware faults (TP_FAULT_RESET)
#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/node.hpp"
#include "tools/estop/control_socket.hpp"
#include "tools/estop/station.hpp"
#include "tp/fault_reset_t.hpp"

namespace {

int RunStation(const tp::CommonOptions& common, const tp::estop::StationOptions& options) {
  auto bus = tp::MakeLcmBus(common.lcm_url);
  tp::estop::ControlServer control(tp::estop::ControlSocketName(options.name, common.lcm_url));
  tp::estop::Station station(*bus, options);
  spdlog::info("tp-estop: station '{}' on {}, state every {} ms, {}", options.name, bus->url(),
               options.period_s * 1e3, options.released_at_start ? "released at start" : "engaged until released");
  while (!tp::StopRequested()) {
    control.Serve(5, [&](const std::string& line) { return station.Command(line); });
    bus->Handle(0);
    station.Update(tp::MonotonicSeconds());
  }
  // A station that stops leaves every process stopped by its silence; say so at once as well.
  station.Shutdown(tp::MonotonicSeconds());
  return 0;
}

int SendEngage(const tp::CommonOptions& common, const std::string& station, const std::string& reason) {
  auto bus = tp::MakeLcmBus(common.lcm_url);
  tp::Publisher<tp::estop_t> pub(*bus, tp::channels::kEstop);
  tp::estop_t m;
  m.instance = tp::NowUtime();
  m.source = "tp estop";
  m.kind = tp::estop_t::ENGAGE;
  m.engaged = true;
  m.reason = reason.substr(0, 256);
  for (int i = 0; i < 3; ++i) {  // UDP may drop one
    if (!pub.Publish(m)) throw std::runtime_error("could not publish on " + common.lcm_url);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  spdlog::info("E-STOP sent on {}", common.lcm_url);
  try {
    spdlog::info("station '{}': {}", station,
                 tp::estop::SendControl(tp::estop::ControlSocketName(station, common.lcm_url), "engage " + reason));
  } catch (const std::exception& e) {
    spdlog::warn("{} (the e-stop event went out; without a station every process stops on its own)", e.what());
  }
  return 0;
}

int SendCommand(const tp::CommonOptions& common, const std::string& station, const std::string& line) {
  const std::string reply = tp::estop::SendControl(tp::estop::ControlSocketName(station, common.lcm_url), line);
  std::printf("%s\n", reply.c_str());
  return reply.rfind("ok", 0) == 0 ? 0 : 2;
}

int SendFaultReset(const tp::CommonOptions& common, const std::string& process) {
  auto bus = tp::MakeLcmBus(common.lcm_url);
  tp::Publisher<tp::fault_reset_t> pub(*bus, tp::channels::kFaultReset);
  tp::fault_reset_t m;
  m.source = "tp estop reset-faults";
  m.target = process;
  for (int i = 0; i < 3; ++i) {
    if (!pub.Publish(m)) throw std::runtime_error("could not publish on " + common.lcm_url);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  spdlog::info("fault reset sent to {} on {}; processes then hold until an enable",
               process.empty() ? "every process" : process, common.lcm_url);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The e-stop: the station process and its commands (docs/security.md, \"The e-stop\")"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::string station = "operator", reason = "operator request", process;
  app.add_option("--station", station, "the station to command (default: operator)");
  app.add_option("--reason", reason, "reason shown in every process' log (engage)");
  tp::estop::StationOptions so;
  app.fallthrough();  // before the subcommands: --lcm-url and --station also after the subcommand
  auto* run = app.add_subcommand("station", "run an e-stop station (publishes its state on TP_ESTOP)");
  run->add_option("--name", so.name, "station name, as the processes' --estop-stations name it");
  double period_ms = 50;
  run->add_option("--period-ms", period_ms, "state period (default 50 ms)")->check(CLI::Range(5.0, 200.0));
  run->add_flag("--released", so.released_at_start, "start released (the stack's own start)");
  std::string await;
  run->add_option("--enable-when-holding", await,
                  "enable once at start, when every one of these processes reports HOLD (comma-separated)");
  auto* engage = app.add_subcommand("engage", "stop everything (the default without a subcommand)");
  engage->add_option("--reason", reason, "reason shown in every process' log");
  auto* release = app.add_subcommand("release", "release the station (processes then hold until an enable)");
  auto* enable = app.add_subcommand("enable", "enable the released processes: they move again from where they are");
  auto* status = app.add_subcommand("status", "print the station's state");
  auto* reset = app.add_subcommand("reset-faults", "clear latched hardware faults (TP_FAULT_RESET); then an enable");
  reset->add_option("--process", process, "only this process (default: every process)");
  app.require_subcommand(0, 1);
  return tp::RunMain(app, argc, argv, &common, [&]() -> int {
    if (*run) {
      so.period_s = period_ms * 1e-3;
      for (size_t at = 0; at < await.size();) {
        const size_t comma = std::min(await.find(',', at), await.size());
        if (comma > at) so.enable_when_holding.push_back(await.substr(at, comma - at));
        at = comma + 1;
      }
      return RunStation(common, so);
    }
    if (*release) return SendCommand(common, station, "release");
    if (*enable) return SendCommand(common, station, "enable");
    if (*status) return SendCommand(common, station, "status");
    if (*reset) return SendFaultReset(common, process);
    return SendEngage(common, station, reason);
  });
}
