#pragma once
// The passivity of each arm's channel across the link (common/tdpa, docs/two_sites.md), from the
// ledgers both sides publish: HAPTIC_<S>_STATE (operator side) and REMOTE_<S>_WRENCH (remote side).
// The figures of report.json's `passivity` key and the series of passivity.png; the sweep
// (test/two_sites/sweep_test.cpp) reads its figures from that key, so both agree by construction.
//
// Alignment: by utime, the publishers' clocks (one host, or two namespaces of one host, share it).
// Each side's observed energy pairs its own ledger with the other side's latest sample by utime,
// not with the delayed copy its controller had received: it is what the channel held, an upper
// bound of what that controller saw.
#include <vector>

#include "tools/report/session.hpp"

namespace tp::report {

// One arm's figures; NaN where the log lacks the side they need.
struct PassivityFigures {
  double dissipated_operator_J = NAN;  // increase of the operator side's dissipated energy over the log
  double dissipated_remote_J = NAN;    // the same for the remote side
  // min over the operator samples of in_op - out_op + (in_rm - out_rm) of the latest remote sample
  // with utime <= the operator sample's (0 before the first one); needs both sides.
  double lowest_channel_energy_J = NAN;
  // Fraction of time the side's controller was active: an interval between two consecutive
  // samples counts when the dissipated energy grew over it; intervals > max_gap_s count as no data.
  double active_fraction_operator = NAN, active_fraction_remote = NAN;
  double drift_max_m = NAN;            // max drift_m of the remote side
};

// Energy over time for the picture (cumulative sums, [J], times [s] since the session start).
struct PassivitySeries {
  std::vector<double> t_operator;          // operator samples
  std::vector<double> channel_J;           // in_op + in_rm - out_op - out_rm (remote held by utime)
  std::vector<double> operator_observed_J; // in_rm - out_op: what the operator side may still render
  std::vector<double> operator_dissipated_J;
  std::vector<double> t_remote;            // remote samples
  std::vector<double> remote_observed_J;   // in_op - out_rm (operator held by utime)
  std::vector<double> remote_dissipated_J;
};

// Increase of a cumulative, non-decreasing sum over the samples: the sum of its steps, where a
// step down (the publisher restarted, its sums from 0) counts the new value as the step.
// step[i] for i >= 1 is that step; step[0] = 0.
std::vector<double> CumulativeSteps(const std::vector<double>& sum);

PassivityFigures ComputePassivity(const std::vector<EnergySample>& operator_side,
                                  const std::vector<EnergySample>& remote_side, double max_gap_s);

PassivitySeries MakePassivitySeries(const std::vector<EnergySample>& operator_side,
                                    const std::vector<EnergySample>& remote_side);

}  // namespace tp::report
