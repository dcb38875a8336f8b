// tp-estop [--reset] [--reason TEXT]: engages the emergency stop on TP_ESTOP (latched in every
// actuator-side process), or requests a reset (refused by processes while a fault persists).
#include <thread>

#include <spdlog/spdlog.h>

#include "common/runtime/cli.hpp"
#include "common/runtime/node.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Engage or reset the emergency stop (TP_ESTOP)"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  bool reset = false;
  std::string reason = "operator request";
  int repeat = 3;
  app.add_flag("--reset", reset, "request a reset instead of engaging");
  app.add_option("--reason", reason, "reason shown in every process' log");
  app.add_option("--repeat", repeat, "send the message this many times, 20 ms apart (UDP may drop one)")
      ->check(CLI::Range(1, 100));
  return tp::RunMain(app, argc, argv, &common, [&] {
    auto bus = tp::MakeLcmBus(common.lcm_url);
    tp::Publisher<tp::estop_t> pub(*bus, tp::channels::kEstop);
    tp::estop_t m;
    m.source = "tp estop";
    m.engage = !reset;
    m.reason = reason;
    for (int i = 0; i < repeat; ++i) {
      if (!pub.Publish(m)) throw std::runtime_error("could not publish on " + common.lcm_url);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    spdlog::info("{} sent on {}", reset ? "e-stop reset request" : "E-STOP", common.lcm_url);
    return 0;
  });
}
