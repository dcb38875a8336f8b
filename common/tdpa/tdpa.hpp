#pragma once
// Time-domain passivity of the delayed position-force channel (Hannaford and Ryu 2002; Ryu,
// Artigas and Preusche's passivity network of the communication channel, Artigas et al. 2010/2011
// for position-force teleoperation with position drift compensation).
//
// The channel is the two-port between the handle (operator side: flow in, effort out) and the
// remote hand (remote side: effort in, flow out). It is passive while the energy it has delivered
// never exceeds the energy it was given. That splits into two one-way budgets, each checked where
// its energy leaves the channel, with the other side's input energy arriving late through the link:
//
//   operator side:  E_in_remote(t - T) - E_out_operator(t) >= 0   (impedance passivity controller)
//   remote side:    E_in_operator(t - T) - E_out_remote(t) >= 0   (admittance passivity controller)
//
// Ports: kAxes independent scalar ports, translation along x, y, z of the operator room W and
// rotation about x, y, z of W (force [N] with displacement [m], torque [N m] with rotation [rad]).
// Per axis rather than per 6-D port: each axis is passive on its own (the sum then is), and a
// controller acts on the axis that generates energy only, not on the grip because of a lift.
//
// Work is counted from displacements per cycle, w = f * dx [J] (not f * v * dt), so the flow the
// remote side commands is exactly the sum of the displacements it received, whatever the message
// timing. A cycle's effort is judged against that cycle's latest displacement (the usual one-sample
// approximation of the time-domain passivity approach).
//
// Lost, late and reordered messages cannot create energy: each side's input energy travels as a
// non-decreasing cumulative sum with the message seq (PeerEnergy). A lost message only means the
// latest sum arrives with the next one; an older seq (reordered, duplicated) is ignored, never
// decreases anything; a sum that goes down with a newer seq is rejected. The budget a side may
// spend is what the far side has provably received, so late data makes the budget smaller, never
// larger. The first message (and a restart of the far process: its seq falls back by more than
// kRestartSeqGap) only sets the baseline: energy the far side put in before we listened is not
// ours to spend.
//
// Pure, allocation-free, no I/O: tp-haptic-arm and tp-teleop-arm hold one each, tests drive them.
#include <cstdint>

#include <Eigen/Core>

namespace tp::tdpa {

constexpr int kAxes = 6;                  // x, y, z translation, then x, y, z rotation, in W
using Axes = Eigen::Matrix<double, kAxes, 1>;
constexpr int64_t kRestartSeqGap = 1000;  // seq falling back by more: the far process restarted

// The far side's cumulative input energy as received, with the rules above.
class PeerEnergy {
 public:
  // Takes the far side's cumulative input energies energy_J[kAxes] (>= 0, non-decreasing per axis)
  // stamped with its message seq. Returns false when not taken: the same seq again (not counted),
  // an older seq, a sum that decreased, a non-finite or negative value (counted in ignored()).
  bool Receive(int64_t seq, const double* energy_J);
  const Axes& energy() const { return energy_; }  // energy received since the baseline [J]
  int64_t ignored() const { return ignored_; }
  int64_t restarts() const { return restarts_; }

 private:
  Axes energy_ = Axes::Zero(), last_raw_ = Axes::Zero();
  int64_t last_seq_ = 0;
  bool has_seq_ = false;
  int64_t ignored_ = 0, restarts_ = 0;
};

// One side's ledger, cumulative since start [J], per axis; all non-decreasing.
struct Ledger {
  Axes in = Axes::Zero();           // energy that entered the channel at this side's port
  Axes out = Axes::Zero();          // energy the channel delivered at this side's port
  Axes dissipated = Axes::Zero();   // energy this side's passivity controller removed
};

// Energy the channel still holds as seen from one side: far side's input minus this side's output.
// >= 0 while the channel is passive.
inline Axes Observed(const PeerEnergy& peer, const Ledger& ledger) {
  return peer.energy() - ledger.out;
}

// Observer only (passivity controller off): books the work f * dx of each axis as this side's
// output (> 0) or input (< 0).
void Observe(const Axes& dx, const Axes& f, Ledger* ledger);

// Operator side (impedance type). The channel takes the handle's displacement dx this cycle and
// gives the force *f it renders on the handle (both per axis, W). Where rendering *f would take
// more out of the channel than the remote side has put in, a variable damping alpha >= 0,
// f' = f - alpha * dx / dt, removes exactly the excess; it never reverses the force on an axis
// (0 <= f'/f <= 1, since the budget is >= 0 when the cycle starts). Updates *ledger.
// Returns the axes it acted on as a bit set (bit i for axis i).
uint32_t ImpedanceStep(const PeerEnergy& peer, const Axes& dx, Axes* f, Ledger* ledger);

// Position drift compensation of the remote side: the offset between what the operator side sent
// and what the remote side commands returns to zero with time constant time_s, no faster than
// max_rate per second, and only with energy the channel holds beyond reserve_J per axis.
struct DriftConfig {
  double time_s = 0.5;
  double max_rate_mps = 0.1;        // translation axes [m/s]
  double max_rate_radps = 0.5;      // rotation axes [rad/s]
  double reserve_J = 0.0;
};

// Remote side (admittance type). The channel takes the force f the remote hand exerts on its
// environment (as fed back, i.e. scaled by the force feedback gain: a passive environment scaled by
// a positive gain stays passive) and gives the displacement *dx the hand is commanded this cycle
// (the received handle displacement on input). Where commanding *dx would take more out of the
// channel than the operator side put in, the displacement is shortened on that axis (the
// admittance form dx' = dx - beta * f * dt, beta >= 0, 0 <= dx'/dx <= 1); the shortfall
// accumulates in *drift (commanded minus sent, per axis). Drift compensation then moves *drift
// back towards zero within the budget that is left. dt_s > 0 is the cycle's length.
// Updates *ledger; returns the axes the passivity controller acted on (bit i for axis i).
uint32_t AdmittanceStep(const PeerEnergy& peer, const DriftConfig& drift_config, double dt_s,
                        const Axes& f, Axes* dx, Axes* drift, Ledger* ledger);

}  // namespace tp::tdpa
