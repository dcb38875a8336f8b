#include "common/tdpa/tdpa.hpp"

#include <algorithm>
#include <cmath>

namespace tp::tdpa {

bool PeerEnergy::Receive(int64_t seq, const double* energy_J) {
  Axes raw;
  for (int i = 0; i < kAxes; ++i) {
    if (!std::isfinite(energy_J[i]) || energy_J[i] < 0) {
      ++ignored_;
      return false;
    }
    raw[i] = energy_J[i];
  }
  const bool restart = has_seq_ && seq < last_seq_ - kRestartSeqGap;
  if (!has_seq_ || restart) {  // baseline only: nothing to spend yet
    if (restart) ++restarts_;
    last_raw_ = raw;
    last_seq_ = seq;
    has_seq_ = true;
    return true;
  }
  if (seq == last_seq_) return false;  // the same message again (a latest-value sample re-read)
  // Older seq: what it carries is already counted (the sums are cumulative).
  // A newer seq with a smaller sum is not a valid counter: rejected whole.
  if (seq < last_seq_ || (raw.array() < last_raw_.array()).any()) {
    ++ignored_;
    return false;
  }
  energy_ += raw - last_raw_;
  last_raw_ = raw;
  last_seq_ = seq;
  return true;
}

namespace {

// Budget of one axis: what the far side put in minus what this side took out, never below 0.
double Budget(const PeerEnergy& peer, const Ledger& ledger, int i) {
  return std::max(0.0, peer.energy()[i] - ledger.out[i]);
}

// Books the net work w of one axis: output when positive, input when negative.
void Book(double w, int i, Ledger* ledger) {
  if (w > 0) {
    ledger->out[i] += w;
  } else {
    ledger->in[i] -= w;
  }
}

}  // namespace

void Observe(const Axes& dx, const Axes& f, Ledger* ledger) {
  for (int i = 0; i < kAxes; ++i) Book(f[i] * dx[i], i, ledger);
}

uint32_t ImpedanceStep(const PeerEnergy& peer, const Axes& dx, Axes* f, Ledger* ledger) {
  uint32_t acted = 0;
  for (int i = 0; i < kAxes; ++i) {
    double w = (*f)[i] * dx[i];  // work of the rendered force on the handle [J]
    const double budget = Budget(peer, *ledger, i);
    if (w > budget) {
      // f' = s f with s = budget / w in [0, 1): the damping alpha = (1 - s) f dt / dx >= 0.
      (*f)[i] *= budget / w;
      ledger->dissipated[i] += w - budget;
      w = budget;
      acted |= 1u << i;
    }
    Book(w, i, ledger);
  }
  return acted;
}

uint32_t AdmittanceStep(const PeerEnergy& peer, const DriftConfig& dc, double dt_s, const Axes& f,
                        Axes* dx, Axes* drift, Ledger* ledger) {
  uint32_t acted = 0;
  const double k = dc.time_s > 0 ? std::min(1.0, dt_s / dc.time_s) : 1.0;
  for (int i = 0; i < kAxes; ++i) {
    double step = (*dx)[i];
    double w = f[i] * step;  // work of the hand on its environment [J]
    const double budget = Budget(peer, *ledger, i);
    if (w > budget) {
      // dx' = s dx with s = budget / w in [0, 1): dx - dx' = beta f dt with beta >= 0.
      const double shortened = step * (budget / w);
      (*drift)[i] += shortened - step;
      step = shortened;
      ledger->dissipated[i] += w - budget;
      w = budget;
      acted |= 1u << i;
    }
    // Drift compensation with what is left of the budget (free where it moves against f).
    if ((*drift)[i] != 0) {
      const double max_step = (i < 3 ? dc.max_rate_mps : dc.max_rate_radps) * dt_s;
      double back = std::clamp(-(*drift)[i] * k, -max_step, max_step);
      const double cost = f[i] * back;
      const double allowed = std::max(0.0, budget - dc.reserve_J - w);
      if (cost > allowed) back *= allowed / cost;
      step += back;
      (*drift)[i] += back;
      w += f[i] * back;
    }
    (*dx)[i] = step;
    Book(w, i, ledger);
  }
  return acted;
}

}  // namespace tp::tdpa
