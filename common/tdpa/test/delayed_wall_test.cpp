// A delayed position-force channel closed in one process, deterministic: an operator's hand on an
// admittance-controlled handle (mass 3 kg, damping 25 N s/m, as config/haptic_arm.yaml), the
// handle's displacement sent over a link with delay, jitter, loss and reordering to a remote hand
// that tracks it exactly, and the hand's contact force (scaled by the force feedback gain) sent back.
// The channel's true energy is computed independently of the observers: the work of the rendered
// force on the handle and of the hand on a spring wall (its stored energy), integrated exactly.
#include <cmath>
#include <cstdio>
#include <deque>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "common/tdpa/tdpa.hpp"

namespace tp::tdpa {
namespace {

struct LinkOptions {
  double delay_s = 0.2;   // each way
  double jitter_s = 0.0;  // uniform in [0, jitter]: reorders messages
  double loss = 0.0;
  uint32_t seed = 1;
};

struct Options {
  LinkOptions link;
  bool passivity = true;
  double wall_x_m = 0.05;          // remote wall position (free motion: far away)
  double wall_stiffness_N_m = 5000;
  double gain = 0.25;              // force feedback gain
  double duration_s = 12.0;
  bool sine = false;               // the hand's target moves sinusoidally instead of a ramp
};

struct Result {
  double min_true_energy_J = INFINITY;      // the channel's energy from the physical work
  double min_observed_J = INFINITY;         // lowest budget seen by either side's observer (any axis)
  double handle_sd_last_third_m = 0;        // oscillation of the handle at the end
  double dissipated_operator_J = 0, dissipated_remote_J = 0;
  double max_track_error_m = 0;             // |remote hand - delayed handle|
};

template <class Msg>
class Link {
 public:
  explicit Link(const LinkOptions& o) : o_(o), rng_(o.seed) {}
  void Send(double now, const Msg& m) {
    if (std::uniform_real_distribution<>(0, 1)(rng_) < o_.loss) return;
    q_.push_back({now + o_.delay_s + std::uniform_real_distribution<>(0, o_.jitter_s)(rng_), m});
  }
  // Delivers every message due at now, in order of arrival (so jitter reorders).
  template <class F>
  void Deliver(double now, F&& f) {
    for (auto it = q_.begin(); it != q_.end();) {
      if (it->first <= now) {
        f(it->second);
        it = q_.erase(it);
      } else {
        ++it;
      }
    }
  }

 private:
  LinkOptions o_;
  std::mt19937 rng_;
  std::deque<std::pair<double, Msg>> q_;
};

// HAPTIC_<S>_STATE (value: handle position) and REMOTE_<S>_WRENCH (value: fed-back force)
// stand-ins, each with its sender's cumulative input energy.
struct Msg {
  int64_t seq;
  double value;
  Axes energy_in;
};

// What one side keeps of the other's messages: the energy by the rules of PeerEnergy, the value
// of the newest seq (latest-value semantics, as the bus's Subscriber).
struct Receiver {
  PeerEnergy peer;
  int64_t seq = -1;
  double value = 0;
  void Take(const Msg& m) {
    peer.Receive(m.seq, m.energy_in.data());
    if (m.seq > seq) {
      seq = m.seq;
      value = m.value;
    }
  }
};

Result Simulate(const Options& o) {
  const double dt = 1e-3, mass = 3.0, damping = 25.0;
  const double k_hand = 300.0, b_hand = 10.0;  // the operator's arm impedance around its target
  Link<Msg> forward(o.link);
  LinkOptions back_link = o.link;
  back_link.seed += 17;
  Link<Msg> back(back_link);
  Receiver at_op, at_remote;
  Ledger ledger_op, ledger_remote;
  DriftConfig drift_config;
  Axes drift = Axes::Zero();

  double x = 0, v = 0, x_prev = 0;       // handle
  double xs = 0;                         // remote hand
  double x_recv_prev = 0;
  double true_energy = 0;
  int64_t seq_f = 0, seq_b = 0;
  const auto wall_energy = [&](double p) {
    const double d = std::max(0.0, p - o.wall_x_m);
    return 0.5 * o.gain * o.wall_stiffness_N_m * d * d;  // scaled environment: what the operator sees
  };
  const int n = static_cast<int>(o.duration_s / dt);
  std::vector<double> late;
  Result r;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    // Operator side.
    back.Deliver(t, [&](const Msg& m) { at_op.Take(m); });
    Axes dx = Axes::Zero(), f = Axes::Zero();
    dx[0] = x - x_prev;
    f[0] = -at_op.value;  // the handle renders the environment's reaction (hand on wall, scaled)
    if (o.passivity) ImpedanceStep(at_op.peer, dx, &f, &ledger_op);
    x_prev = x;
    const double target = o.sine ? 0.1 * std::sin(2 * M_PI * 0.5 * t) : std::min(0.1, 0.05 * t);
    const double f_hand = k_hand * (target - x) - b_hand * v;
    v += dt * (f_hand + f[0] - damping * v) / mass;
    const double x_next = x + dt * v;
    true_energy -= f[0] * (x_next - x);  // work the handle does on the channel
    x = x_next;
    forward.Send(t, {seq_f++, x, ledger_op.in});

    // Remote side.
    forward.Deliver(t, [&](const Msg& m) { at_remote.Take(m); });
    const double x_recv = at_remote.value;
    Axes cmd = Axes::Zero(), fs = Axes::Zero();
    cmd[0] = x_recv - x_recv_prev;
    x_recv_prev = x_recv;
    fs[0] = o.gain * o.wall_stiffness_N_m * std::max(0.0, xs - o.wall_x_m);
    if (o.passivity) AdmittanceStep(at_remote.peer, drift_config, dt, fs, &cmd, &drift, &ledger_remote);
    const double e0 = wall_energy(xs);
    xs += cmd[0];
    true_energy -= wall_energy(xs) - e0;  // work the hand does on the wall, taken from the channel
    back.Send(t, {seq_b++, o.gain * o.wall_stiffness_N_m * std::max(0.0, xs - o.wall_x_m),
                  ledger_remote.in});

    r.min_true_energy_J = std::min(r.min_true_energy_J, true_energy);
    if (o.passivity) {
      r.min_observed_J = std::min({r.min_observed_J, Observed(at_op.peer, ledger_op).minCoeff(),
                                   Observed(at_remote.peer, ledger_remote).minCoeff()});
    }
    r.max_track_error_m = std::max(r.max_track_error_m, std::abs(xs - x_recv));
    if (k > 2 * n / 3) late.push_back(x);
  }
  double mean = 0, sq = 0;
  for (double p : late) mean += p / late.size();
  for (double p : late) sq += (p - mean) * (p - mean) / late.size();
  r.handle_sd_last_third_m = std::sqrt(sq);
  r.dissipated_operator_J = ledger_op.dissipated.sum();
  r.dissipated_remote_J = ledger_remote.dissipated.sum();
  std::printf("[ measured ] delay %.0f ms jitter %.0f ms loss %.0f %% passivity %d: lowest true "
              "energy %.4f J, lowest observed %.4f J, handle sd last third %.2f mm, dissipated "
              "%.3f / %.3f J, hand penetration at the end %.1f mm (handle %.1f mm)\n",
              1e3 * o.link.delay_s, 1e3 * o.link.jitter_s, 100 * o.link.loss, o.passivity,
              r.min_true_energy_J, r.min_observed_J, 1e3 * r.handle_sd_last_third_m,
              r.dissipated_operator_J, r.dissipated_remote_J, 1e3 * (xs - o.wall_x_m),
              1e3 * (x - o.wall_x_m));
  return r;
}

// Tolerance of "passive" for the true energy: the observers judge a cycle's work with the force
// known at its start (the hand's force before its step, the handle's force against its last
// step), the true work integrates the force over the step. On the wall that misses about
// 1/2 gain K dx^2 per cycle of approach (1250 N/m, 0.1 mm per cycle: 6 uJ per cycle, some
// 0.06 J over the approach). Measured: -0.08 J at worst here, against -97 to -373 J without the
// controllers. The observers' own energy is >= 0 exactly (to rounding).
constexpr double kEnergyToleranceJ = 0.1;

TEST(DelayedWall, OscillatesAndGeneratesEnergyWithoutPassivity) {
  for (double delay : {0.1, 0.2, 0.4}) {
    Options o;
    o.link.delay_s = delay;
    o.passivity = false;
    const Result r = Simulate(o);
    EXPECT_LT(r.min_true_energy_J, -1.0) << "delay " << delay;
    EXPECT_GT(r.handle_sd_last_third_m, 0.005) << "delay " << delay;
  }
}

TEST(DelayedWall, StaysPassiveAndStillWithPassivity) {
  for (double delay : {0.1, 0.2, 0.4}) {
    Options o;
    o.link.delay_s = delay;
    const Result r = Simulate(o);
    EXPECT_GT(r.min_true_energy_J, -kEnergyToleranceJ) << "delay " << delay;
    EXPECT_GE(r.min_observed_J, -1e-9) << "delay " << delay;
    EXPECT_LT(r.handle_sd_last_third_m, 0.001) << "delay " << delay;
    EXPECT_GT(r.dissipated_operator_J + r.dissipated_remote_J, 0.0) << "delay " << delay;
  }
}

TEST(DelayedWall, StaysPassiveWithJitterReorderingAndLoss) {
  for (double loss : {0.02, 0.1, 0.3}) {
    Options o;
    o.link.delay_s = 0.15;
    o.link.jitter_s = 0.015;  // 1 kHz messages 15 ms jitter: heavily reordered
    o.link.loss = loss;
    const Result r = Simulate(o);
    EXPECT_GT(r.min_true_energy_J, -kEnergyToleranceJ) << "loss " << loss;
    EXPECT_GE(r.min_observed_J, -1e-9) << "loss " << loss;
    EXPECT_LT(r.handle_sd_last_third_m, 0.001) << "loss " << loss;
  }
}

TEST(DelayedWall, FreeMotionLeavesTheControllersInactive) {
  Options o;
  o.wall_x_m = 10.0;  // never reached
  o.sine = true;
  o.link.delay_s = 0.3;
  o.link.jitter_s = 0.03;
  o.link.loss = 0.1;
  const Result r = Simulate(o);
  EXPECT_EQ(r.dissipated_operator_J, 0.0);
  EXPECT_EQ(r.dissipated_remote_J, 0.0);
  EXPECT_LT(r.max_track_error_m, 1e-12);  // the hand is exactly where the latest handle state says
}

}  // namespace
}  // namespace tp::tdpa
