// two_sites_loop_master: the operator side of the stand-in delay loop (see stand_in_loop.hpp).
// 1 kHz: publishes the handle on HAPTIC_LEFT_STATE, renders REMOTE_LEFT_WRENCH through the
// admittance. First it holds the handle at the wall's equilibrium penetration until the loop has
// closed through the network (the feedback matches the push for hold_s), then releases it with
// the operator force stepped by step_N and records the handle for run_s. Writes
//   result damping_Ns_m B critical_Ns_m Bc first_p2p_m .. last_p2p_m .. ratio .. ...
// to --out and exits 0; exits 2 if the feedback never settles.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include <spdlog/spdlog.h>

#include "common/runtime/cli.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "test/two_sites/stand_in_loop.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/wrench_t.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Master side of the stand-in force-feedback loop"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  tp::two_sites::LoopModel m;
  double run_s = 6, window_s = 1, hold_s = 0.5, settle_timeout_s = 15, stale_s = 0.1;
  double round_trip_s = 0.1;
  std::string out;
  app.add_option("--mass", m.mass_kg, "admittance mass [kg]")->check(CLI::Range(0.1, 100.0));
  app.add_option("--damping", m.damping_Ns_m, "admittance damping [N s/m]")->check(CLI::Range(0.0, 10000.0));
  app.add_option("--stiffness", m.wall_stiffness_N_m, "remote wall stiffness (sets the hold position) [N/m]")
      ->check(CLI::Range(1.0, 1e6));
  app.add_option("--push", m.push_N, "operator force while settling [N]")->check(CLI::Range(0.1, 100.0));
  app.add_option("--step", m.step_N, "operator force step at release [N]")->check(CLI::Range(-50.0, 50.0));
  app.add_option("--round-trip", round_trip_s, "expected round-trip delay, for the report [s]")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--run-s", run_s, "recording time after release [s]")->check(CLI::Range(1.0, 600.0));
  app.add_option("--window-s", window_s, "peak-to-peak window [s]")->check(CLI::Range(0.1, 100.0));
  app.add_option("--out", out, "report file")->required();
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (2 * window_s > run_s) throw std::runtime_error("--window-s must be at most half of --run-s");
    auto bus = tp::MakeLcmBus(common.lcm_url);
    tp::Subscriber<tp::wrench_t> feedback(*bus, tp::channels::RemoteWrench("LEFT"),
                                          [](const tp::wrench_t& w) -> std::string {
                                            if (!tp::AllFinite(w.force)) return "non-finite force";
                                            if (std::abs(w.force[0]) > 1e4) return "implausible force";
                                            return "";
                                          });
    tp::Publisher<tp::haptic_state_t> state_pub(*bus, tp::channels::HapticState("LEFT"));
    tp::BusThread bus_thread(*bus);
    tp::LoopConfig lc;
    lc.period_s = 0.001;
    lc.max_consecutive_overruns = 1 << 30;  // a test program on a shared machine
    tp::PeriodicLoop loop(lc);

    const double x_hold = m.wall_x_m + m.push_N / m.wall_stiffness_N_m;
    double x = x_hold, v = 0, settled_since = -1, released_at = -1, started = -1;
    int64_t stale_cycles = 0;
    double max_age = 0;
    std::vector<double> xs, ts;  // handle position and time since release
    xs.reserve(static_cast<size_t>(run_s / lc.period_s) + 10);
    ts.reserve(xs.capacity());
    tp::haptic_state_t s{};
    s.side = tp::haptic_state_t::LEFT;
    s.quat_WE[0] = 1;
    bool settled = false;
    loop.Run([&](const tp::LoopTick& tick) {
      if (started < 0) started = tick.now_s;
      tp::Sample<tp::wrench_t> fb;
      const bool fresh = feedback.Get(&fb) && fb.Age(tick.now_s) <= stale_s && fb.msg.valid;
      const double f_hand = fresh ? fb.msg.force[0] : 0.0;  // stale: render nothing
      s.flags = fresh ? 0 : tp::haptic_state_t::FLAG_FEEDBACK_STALE;
      if (released_at < 0) {
        // Hold until the loop has closed: the remote force matches the push for hold_s.
        const bool matches = fresh && std::abs(f_hand - m.push_N) < 0.02 * m.push_N;
        if (!matches) settled_since = -1;
        else if (settled_since < 0) settled_since = tick.now_s;
        if (settled_since >= 0 && tick.now_s - settled_since >= hold_s) released_at = tick.now_s;
        if (tick.now_s - started > settle_timeout_s) return false;
        s.flags |= tp::haptic_state_t::FLAG_HOLDING;
      } else {
        if (!fresh) ++stale_cycles;
        if (fresh) max_age = std::max(max_age, fb.Age(tick.now_s));
        // Integrate over the real elapsed time (a late cycle must not slow the model's clock
        // against the network's), bounded so one long stall cannot blow up the step.
        const double dt = std::clamp(tick.dt_s, 0.0, 0.005);
        tp::two_sites::AdmittanceStep(m, m.push_N + m.step_N, f_hand, dt, &x, &v);
        xs.push_back(x);
        ts.push_back(tick.now_s - released_at);
        if (tick.now_s - released_at >= run_s) {
          settled = true;
          return false;
        }
      }
      s.p_WE_W[0] = x;
      s.v_WE_W[0] = v;
      s.p_WE_ref_W[0] = x;
      s.f_environment_W[0] = -f_hand;
      s.f_operator_W[0] = released_at < 0 ? m.push_N : m.push_N + m.step_N;
      state_pub.Publish(s);
      return true;
    });
    bus_thread.Stop();
    std::ofstream f(out);
    if (!settled) {
      f << "error no_settled_feedback last_age_s " << feedback.Age(tp::MonotonicSeconds()) << "\n";
      spdlog::error("the feedback never matched the push: is the loop closed through the bridges?");
      return 2;
    }
    // Windows by time: [0, window) after release and the last window before the end.
    const size_t first_end = static_cast<size_t>(
        std::lower_bound(ts.begin(), ts.end(), window_s) - ts.begin());
    const size_t last_begin = static_cast<size_t>(
        std::lower_bound(ts.begin(), ts.end(), ts.back() - window_s) - ts.begin());
    const double first = tp::two_sites::PeakToPeak(xs, 0, first_end);
    const double last = tp::two_sites::PeakToPeak(xs, last_begin, xs.size());
    double max_dev = 0;
    const double x_final = m.wall_x_m + (m.push_N + m.step_N) / m.wall_stiffness_N_m;
    for (double xi : xs) max_dev = std::max(max_dev, std::abs(xi - x_final));
    const tp::RxCounters rx = feedback.counters();
    f << "result damping_Ns_m " << m.damping_Ns_m << " critical_Ns_m "
      << tp::two_sites::CriticalDamping(m.mass_kg, m.wall_stiffness_N_m, round_trip_s)
      << " first_p2p_m " << first << " last_p2p_m " << last << " ratio "
      << (first > 0 ? last / first : 0.0) << " max_dev_m " << max_dev << " samples " << xs.size()
      << " stale_cycles " << stale_cycles << " max_feedback_age_s " << max_age << " rx_lost "
      << rx.lost << " rx_rejected " << rx.rejected << "\n";
    spdlog::info("B {} N s/m: peak-to-peak first {:.2f} mm, last {:.2f} mm", m.damping_Ns_m,
                 first * 1e3, last * 1e3);
    return 0;
  });
}
