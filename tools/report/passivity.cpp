#include "tools/report/passivity.hpp"

#include <algorithm>
#include <functional>
#include <numeric>

#include "tools/report/metrics.hpp"

namespace tp::report {

namespace {

using Field = std::function<double(const EnergySample&)>;

std::vector<double> Values(const std::vector<EnergySample>& v, const Field& f) {
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& x : v) out.push_back(f(x));
  return out;
}

double Times(const EnergySample& x) { return x.t; }
double Net(const EnergySample& x) { return x.in_J - x.out_J; }
double In(const EnergySample& x) { return x.in_J; }
double Dissipated(const EnergySample& x) { return x.dissipated_J; }

// f of the latest `other` sample with t <= each of `times` (sorted), 0 before the first one.
std::vector<double> Held(const std::vector<EnergySample>& other, const std::vector<double>& times,
                         const Field& f) {
  std::vector<double> out;
  out.reserve(times.size());
  size_t j = 0;
  double value = 0;
  for (double t : times) {
    while (j < other.size() && other[j].t <= t) value = f(other[j++]);
    out.push_back(value);
  }
  return out;
}

// The dissipated energy since the first sample, at each sample.
std::vector<double> DissipatedSinceStart(const std::vector<EnergySample>& v) {
  std::vector<double> steps = CumulativeSteps(Values(v, Dissipated));
  std::partial_sum(steps.begin(), steps.end(), steps.begin());
  return steps;
}

double ActiveFraction(const std::vector<EnergySample>& v, double max_gap_s) {
  const std::vector<double> steps = CumulativeSteps(Values(v, Dissipated));
  std::vector<bool> on(v.size(), false);  // sample i holds over (t_i, t_i+1]: active when it grew there
  for (size_t i = 0; i + 1 < v.size(); ++i) on[i] = steps[i + 1] > 0;
  return TimeFraction(Values(v, Times), on, max_gap_s);
}

double LowestChannelEnergy(const std::vector<EnergySample>& op, const std::vector<EnergySample>& rm) {
  const std::vector<double> remote_net = Held(rm, Values(op, Times), Net);
  double lowest = INFINITY;
  for (size_t i = 0; i < op.size(); ++i) lowest = std::min(lowest, Net(op[i]) + remote_net[i]);
  return lowest;
}

}  // namespace

std::vector<double> CumulativeSteps(const std::vector<double>& sum) {
  std::vector<double> step(sum.size(), 0.0);
  for (size_t i = 1; i < sum.size(); ++i) step[i] = sum[i] >= sum[i - 1] ? sum[i] - sum[i - 1] : sum[i];
  return step;
}

PassivityFigures ComputePassivity(const std::vector<EnergySample>& op, const std::vector<EnergySample>& rm,
                                  double max_gap_s) {
  PassivityFigures p;
  if (!op.empty()) {
    p.dissipated_operator_J = DissipatedSinceStart(op).back();
    p.active_fraction_operator = ActiveFraction(op, max_gap_s);
  }
  if (!rm.empty()) {
    p.dissipated_remote_J = DissipatedSinceStart(rm).back();
    p.active_fraction_remote = ActiveFraction(rm, max_gap_s);
    p.drift_max_m = 0;
    for (const auto& x : rm) p.drift_max_m = std::max(p.drift_max_m, x.drift_m);
  }
  if (!op.empty() && !rm.empty()) p.lowest_channel_energy_J = LowestChannelEnergy(op, rm);
  return p;
}

PassivitySeries MakePassivitySeries(const std::vector<EnergySample>& op, const std::vector<EnergySample>& rm) {
  PassivitySeries s;
  s.t_operator = Values(op, Times);
  s.t_remote = Values(rm, Times);
  const std::vector<double> remote_net = Held(rm, s.t_operator, Net), remote_in = Held(rm, s.t_operator, In);
  const std::vector<double> operator_in = Held(op, s.t_remote, In);
  for (size_t i = 0; i < op.size(); ++i) {
    s.channel_J.push_back(Net(op[i]) + remote_net[i]);
    s.operator_observed_J.push_back(remote_in[i] - op[i].out_J);
  }
  for (size_t i = 0; i < rm.size(); ++i) s.remote_observed_J.push_back(operator_in[i] - rm[i].out_J);
  s.operator_dissipated_J = DissipatedSinceStart(op);
  s.remote_dissipated_J = DissipatedSinceStart(rm);
  return s;
}

}  // namespace tp::report
