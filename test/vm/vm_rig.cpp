// tp-vm-rig: the world of tp-platform inside the CAN test guest (test/vm/run_vm_test.py). The four
// simulated wheel modules (tp_wheel_sim) answer on a CAN interface through the same CanBus the
// platform uses (SocketCAN on vcan0 in the guest), the two haptic arms report handles that an
// operator carries along a short path (HAPTIC_<S>_STATE over LCM), the tracker reports the true
// platform pose (TRACKING_PLATFORM). A fixed script then injects the two faults:
//
//   ready    the platform reports wheels and handles fresh (it waits for the modules first)
//   walk     the operator walks 0.4 m along +x at 0.2 m/s; the platform follows and settles
//   silent   walking again, module FL goes silent; the platform must stop; FL answers again
//   recover  the platform resumes by itself once every module answered for stale_recovery_s
//   down     walking again, `ip link set <if> down`; the platform must stop; later `... up`
//   resume   the platform resumes
//
// Every cycle writes one line to OUT/rig.csv (truth, the latest PLATFORM_STATE, the platform's
// heartbeat state); OUT/events.txt has each script event with its wall-clock time [us since the
// epoch], the clock candump stamps frames with. The host checks both against OUT/candump.log.
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/can/can_bus.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "master/wheel_sim/platform_sim.hpp"
#include "test/platform/fake_arms.hpp"
#include "tools/estop/station.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/tracking_platform_t.hpp"

extern char** environ;

namespace {

enum class Phase { kReady, kWalk, kSettle, kSilent, kRecover, kDown, kUp, kResume, kDone };
const char* Name(Phase p) {
  switch (p) {
    case Phase::kReady: return "ready";
    case Phase::kWalk: return "walk";
    case Phase::kSettle: return "settle";
    case Phase::kSilent: return "silent";
    case Phase::kRecover: return "recover";
    case Phase::kDown: return "down";
    case Phase::kUp: return "up";
    case Phase::kResume: return "resume";
    case Phase::kDone: return "done";
  }
  return "?";
}

constexpr double kWalkSpeed = 0.2;      // operator's walking speed [m/s]
constexpr double kWalkTime = 2.0;       // first walk: 0.4 m
constexpr double kFaultAfter = 1.0;     // walking this long before a fault is injected [s]
constexpr double kFaultHold = 1.5;      // the fault lasts this long [s]
constexpr double kPhaseTimeout = 20.0;  // a phase that waits for the platform gives up [s]

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tp-vm-rig: simulated wheel modules on a CAN interface, fake haptic arms and "
               "tracker, and a fault script, for the SocketCAN test in a VM"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  std::string can_spec = "socketcan:vcan0";
  std::string out_dir = ".";
  app.add_option("--can", can_spec, "the modules' CAN bus: socketcan:IF or lcm");
  app.add_option("--out", out_dir, "folder for rig.csv and events.txt");
  std::string ip = "ip";
  app.add_option("--ip", ip, "the iproute2 program that takes the interface down and up");
  return tp::RunMain(app, argc, argv, &options, [&]() -> int {
    auto bus = tp::MakeLcmBus(options.lcm_url);
    const size_t colon = can_spec.find(':');
    const std::string backend = can_spec.substr(0, colon);
    const std::string interface = colon == std::string::npos ? "" : can_spec.substr(colon + 1);
    std::unique_ptr<tp::CanBus> can = tp::MakeModuleCanBus(backend, interface, *bus);
    tp::PlatformSim sim(tp::PlatformSimConfig{});
    tp::platform_test::FakeArms arms;
    tp::platform_test::OptimalHandlesInP(arms.mounting, arms.r_opt, 0.4, &arms.p_WL, &arms.p_WR);
    tp::Publisher<tp::haptic_state_t> left(*bus, tp::channels::HapticState("LEFT"));
    tp::Publisher<tp::haptic_state_t> right(*bus, tp::channels::HapticState("RIGHT"));
    tp::Publisher<tp::tracking_platform_t> tracking(*bus, tp::channels::kTrackingPlatform);
    tp::Subscriber<tp::platform_state_t> state_sub(*bus, tp::channels::kPlatformState);
    int8_t platform_hb = -1;
    std::string platform_status;
    tp::Subscriber<tp::heartbeat_t> hb_sub(*bus, tp::channels::kHeartbeat, {}, tp::Publishers::kMany);
    // The operator's e-stop station: released at the start, and an enable whenever the platform
    // holds for one (at the start, and after each fault it recovered from).
    tp::estop::StationOptions station_options;
    station_options.released_at_start = true;
    tp::estop::Station station(*bus, station_options);

    FILE* csv = std::fopen((out_dir + "/rig.csv").c_str(), "w");
    FILE* events = std::fopen((out_dir + "/events.txt").c_str(), "w");
    if (!csv || !events) throw std::runtime_error("tp-vm-rig: cannot write into --out " + out_dir);
    std::fprintf(csv, "utime,phase,x,y,psi,speed,ps_utime,ps_x,ps_y,ps_psi,ps_cmd_speed,ps_flags,"
                      "hb_state,frames_in,frames_out,send_failed\n");
    auto event = [&](const std::string& what) {
      std::fprintf(events, "%lld %s\n", static_cast<long long>(tp::NowUtime()), what.c_str());
      std::fflush(events);
      spdlog::info("tp-vm-rig: {}", what);
    };
    // `ip link set IF down|up`, started without waiting (the modules must go on answering while
    // it runs: a fork and exec take a while in an emulated guest). It takes effect somewhere
    // between the events "link_down" and "link_down done"; the bus itself shows when.
    pid_t link_pid = -1;
    std::string link_done;
    auto link = [&](const char* updown) {
      event(std::string("link_") + updown);
      std::vector<std::string> words = {ip, "link", "set", interface, updown};
      std::vector<char*> argv;
      for (std::string& w : words) argv.push_back(w.data());
      argv.push_back(nullptr);
      if (posix_spawnp(&link_pid, ip.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
        spdlog::error("tp-vm-rig: cannot run '{}'", ip);
        link_pid = -1;
      }
      link_done = std::string("link_") + updown + " done";
    };
    auto reap_link = [&] {
      int status = 0;
      if (link_pid > 0 && waitpid(link_pid, &status, WNOHANG) == link_pid) {
        link_pid = -1;
        event(link_done);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
          spdlog::error("tp-vm-rig: '{} link set {} ...' failed (status {})", ip, interface, status);
        }
      }
    };

    Phase phase = Phase::kReady;
    double phase_start = 0, t = 0;
    bool walking = false, failed = false, silenced = false;
    double fault_t = 0;
    std::vector<tp::CanFrame> out;
    out.reserve(64);
    tp::CanFrame in[64];
    int64_t frames_in = 0;
    auto enter = [&](Phase p) {
      phase = p;
      phase_start = t;
      event(std::string("phase ") + Name(p));
    };
    // The platform runs and follows: wheels and handles fresh, not stopped.
    auto platform_running = [&](const tp::platform_state_t& s) {
      const int32_t stop_bits = int32_t{tp::platform_state_t::FLAG_WHEEL_STALE} |
                                int32_t{tp::platform_state_t::FLAG_WHEEL_FAULT} |
                                int32_t{tp::platform_state_t::FLAG_HANDLES_STALE} |
                                int32_t{tp::platform_state_t::FLAG_STOPPED};
      return (s.flags & stop_bits) == 0 && platform_hb == tp::heartbeat_t::RUNNING;
    };
    hb_sub.OnMessage([&](const tp::Sample<tp::heartbeat_t>& s) {
      if (s.msg.process != "tp-platform") return;
      platform_hb = s.msg.state;
      if (s.msg.status != platform_status) {
        platform_status = s.msg.status;
        std::fprintf(events, "%lld platform_status %d %s\n", static_cast<long long>(s.msg.utime),
                     s.msg.state, s.msg.status.c_str());
        std::fflush(events);
      }
    });
    event(std::string("start ") + can->name());

    constexpr double kDt = 0.004;  // 250 Hz, four 1 ms module steps per cycle
    tp::LoopConfig lc;
    lc.period_s = kDt;
    lc.max_consecutive_overruns = 1 << 30;  // an emulated guest is late now and then
    lc.dispatch = bus.get();
    tp::PeriodicLoop loop(lc);
    tp::FixedStepClock clock(0.001, 40);
    double next_enable_t = 0;
    loop.Run([&](const tp::LoopTick& tick) {
      for (int n; (n = can->Receive(in, 64)) > 0;) {
        for (int i = 0; i < n; ++i) sim.OnFrame(in[i]);
        frames_in += n;
      }
      const int steps = clock.Take(tick);
      const double dt = 0.001 * steps;
      out.clear();
      for (int i = 0; i < steps; ++i) sim.Step(0.001, &out);
      for (const tp::CanFrame& f : out) can->Send(f);
      t += dt;
      station.Update(t);
      if (platform_hb == tp::heartbeat_t::HOLD && t >= next_enable_t) {
        event("enable");
        station.Enable();
        next_enable_t = t + 0.5;
      }
      if (walking) {
        arms.p_WL.x() += kWalkSpeed * dt;
        arms.p_WR.x() += kWalkSpeed * dt;
      }
      // Handles at 125 Hz and the tracker at 62.5 Hz (the platform's timeouts: 50 and 100 ms):
      // an emulated guest has little CPU to spare.
      if (tick.cycle % 2 == 0) {
        tp::haptic_state_t l = arms.State(tp::haptic_state_t::LEFT, sim.x(), sim.y(), sim.psi());
        left.Publish(l);
        tp::haptic_state_t r = arms.State(tp::haptic_state_t::RIGHT, sim.x(), sim.y(), sim.psi());
        right.Publish(r);
      }
      if (tick.cycle % 4 == 0) {
        tp::tracking_platform_t tr{};
        tr.x = sim.x();
        tr.y = sim.y();
        tr.psi = sim.psi();
        tr.vx = sim.vx();
        tr.vy = sim.vy();
        tr.psi_dot = sim.psi_dot();
        tracking.Publish(tr);
      }

      tp::Sample<tp::platform_state_t> ps{};
      const bool have_state = state_sub.Get(&ps);
      const tp::CanBusCounters cc = can->counters();
      std::fprintf(csv, "%lld,%s,%.5f,%.5f,%.5f,%.5f,%lld,%.5f,%.5f,%.5f,%.5f,%d,%d,%lld,%lld,%lld\n",
                   static_cast<long long>(tp::NowUtime()), Name(phase), sim.x(), sim.y(),
                   sim.psi(), std::hypot(sim.vx(), sim.vy()),
                   static_cast<long long>(have_state ? ps.msg.utime : 0), ps.msg.x, ps.msg.y,
                   ps.msg.psi, std::hypot(ps.msg.cmd_vx, ps.msg.cmd_vy), ps.msg.flags, platform_hb,
                   static_cast<long long>(frames_in), static_cast<long long>(cc.sent),
                   static_cast<long long>(cc.send_failed));

      reap_link();
      const double in_phase = t - phase_start;
      const bool running = have_state && platform_running(ps.msg);
      const bool at_rest = std::hypot(sim.vx(), sim.vy()) < 1e-3 && std::abs(sim.psi_dot()) < 1e-3;
      const bool moving = std::hypot(sim.vx(), sim.vy()) > 0.1;
      // A phase that waits for the platform gives up after kPhaseTimeout.
      auto give_up_unless = [&](bool condition) {
        if (!condition && in_phase > kPhaseTimeout) {
          spdlog::error("tp-vm-rig: phase '{}' timed out after {:.0f} s (platform: '{}')",
                        Name(phase), kPhaseTimeout, platform_status);
          failed = true;
          enter(Phase::kDone);
        }
      };
      auto wait_for = [&](bool condition, Phase next) {
        if (condition) enter(next);
        give_up_unless(condition);
      };
      switch (phase) {
        case Phase::kReady:
          wait_for(running, Phase::kWalk);
          break;
        case Phase::kWalk:
          walking = in_phase < kWalkTime;
          if (in_phase >= kWalkTime + 1.5) enter(Phase::kSettle);
          break;
        case Phase::kSettle:
          wait_for(at_rest && running, Phase::kSilent);
          break;
        case Phase::kSilent:
          // The fault comes while the platform follows the walking operator (not during a stop
          // of its own: an emulated guest is late now and then, and a late module is stale).
          walking = !silenced || t < fault_t + 0.3;
          if (!silenced && in_phase >= kFaultAfter && running && moving) {
            silenced = true;
            fault_t = t;
            sim.SetModuleSilent(0, true);
            event("silent FL");
          }
          give_up_unless(silenced);  // when the platform never followed
          if (silenced && t >= fault_t + kFaultHold) {
            sim.SetModuleSilent(0, false);
            event("answering FL");
            enter(Phase::kRecover);
          }
          break;
        case Phase::kRecover:
          wait_for(running, Phase::kDown);
          break;
        case Phase::kDown:
          walking = true;
          if (in_phase >= kFaultAfter && running && moving) {
            fault_t = t;
            link("down");
            enter(Phase::kUp);
          } else {
            give_up_unless(false);
          }
          break;
        case Phase::kUp:
          walking = t < fault_t + 0.3;
          if (in_phase >= kFaultHold) {
            link("up");
            enter(Phase::kResume);
          }
          break;
        case Phase::kResume:
          wait_for(running && link_pid < 0, Phase::kDone);
          break;
        case Phase::kDone:
          break;
      }
      return phase != Phase::kDone;
    });
    event(failed ? "end failed" : "end ok");
    std::fclose(csv);
    std::fclose(events);
    return failed ? 1 : 0;
  });
}
