// tp-progress: one live line of a running session: scenario time, distance walked, platform speed,
// manipulability of each arm, remote box height. Used by `tools/tp demo`; stops on SIGINT/SIGTERM.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include "common/runtime/cli.hpp"
#include "common/runtime/node.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/tracking_operator_t.hpp"

namespace {

// Distance walked from the tracked torso, counted in >= 1 cm steps so tracker noise does not add up.
struct Walk {
  double walked = 0, last_x = NAN, last_y = NAN, t0 = NAN;  // t0: the first torso position's time

  void Take(const tp::Sample<tp::tracking_operator_t>& s) {
    if (s.msg.stale || !std::isfinite(s.msg.p_WT[0])) return;
    if (std::isnan(t0)) t0 = s.receive_time_s;
    if (std::isnan(last_x)) {
      last_x = s.msg.p_WT[0];
      last_y = s.msg.p_WT[1];
    }
    const double d = std::hypot(s.msg.p_WT[0] - last_x, s.msg.p_WT[1] - last_y);
    if (d >= 0.01) {
      walked += d;
      last_x = s.msg.p_WT[0];
      last_y = s.msg.p_WT[1];
    }
  }
};

// The sampled figures of one line (NaN when not heard).
struct Sampled {
  double v = NAN, ml = NAN, mr = NAN, box_z = NAN;
};

// The 1 kHz streams are sampled: subscribed only for the moment of one line (at most 0.1 s), so
// this process does not wake for every one of their messages while the loops run beside it (on
// lanes, a channel nobody here listens to costs this process nothing).
Sampled SampleStreams(const std::string& lcm_url, double now) {
  Sampled out;
  auto sample_bus = tp::MakeLcmBus(lcm_url, /*self_test=*/false);
  tp::Subscriber<tp::platform_state_t> platform(*sample_bus, tp::channels::kPlatformState);
  tp::Subscriber<tp::haptic_state_t> left(*sample_bus, tp::channels::HapticState("LEFT"));
  tp::Subscriber<tp::haptic_state_t> right(*sample_bus, tp::channels::HapticState("RIGHT"));
  tp::Subscriber<tp::remote_state_t> remote(*sample_bus, tp::channels::kRemoteState);
  tp::BusThread sample_thread(*sample_bus);
  const double until = now + 0.1;
  while (tp::MonotonicSeconds() < until &&
         !(platform.Latest() && left.Latest() && right.Latest() && remote.Latest())) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (auto p = platform.Latest()) out.v = std::hypot(p->msg.vx, p->msg.vy);
  if (auto l = left.Latest()) out.ml = l->msg.manipulability;
  if (auto r = right.Latest()) out.mr = r->msg.manipulability;
  if (auto rs = remote.Latest()) {
    for (const auto& o : rs->msg.objects)
      if (o.name == "box") out.box_z = o.p[2];
  }
  sample_thread.Stop();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Live one-line progress of a running session"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  double rate_hz = 5.0;
  app.add_option("--rate", rate_hz, "refresh rate [Hz]")->check(CLI::Range(0.1, 50.0));
  return tp::RunMain(app, argc, argv, &common, [&] {
    auto bus = tp::MakeLcmBus(common.lcm_url);
    tp::Subscriber<tp::tracking_operator_t> op(*bus, tp::channels::kTrackingOperator);
    Walk walk;
    op.OnMessage([&](const tp::Sample<tp::tracking_operator_t>& s) { walk.Take(s); });
    tp::BusThread thread(*bus);
    const bool tty = isatty(STDOUT_FILENO);
    double next_plain = 0;
    while (!tp::StopRequested()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate_hz));
      const double now = tp::MonotonicSeconds();
      if (!tty && now < next_plain) continue;
      const double t = std::isnan(walk.t0) ? 0.0 : now - walk.t0;
      const Sampled x = SampleStreams(common.lcm_url, now);
      char line[256];
      snprintf(line, sizeof(line),
               "t %6.1f s | walked %5.2f m | platform %4.2f m/s | manipulability L %4.2f R %4.2f m/s | box z %5.2f m",
               t, walk.walked, x.v, x.ml, x.mr, x.box_z);
      if (tty) {
        printf("\r%s\033[K", line);
        fflush(stdout);
      } else {
        printf("%s\n", line);
        fflush(stdout);
        next_plain = now + 5.0;
      }
    }
    if (tty) printf("\n");
    return 0;
  });
}
