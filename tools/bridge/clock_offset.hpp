#pragma once
// Clock offset between the two sites from the bridge's ping exchange, NTP style (RFC 5905's
// on-wire calculation with its clock filter). A pong that arrives at local wall time t4 after a
// round trip rtt carries in its datagram header the peer's wall time t3 at which it was sent; the
// ping left at t1 = t4 - rtt (local), so t3 - offset lies in [t1, t4]:
//   offset = peer clock - local clock = t3 - t4 + rtt / 2,   uncertainty +- rtt / 2
// (exact when both directions take equally long; never beyond the bound whatever the asymmetry).
// The estimate is the sample of least round trip among the last kWindow (the least queueing, the
// tightest bound), its uncertainty grown by a clock drift allowance since it was taken.
// Pure, no I/O.
#include <array>
#include <cstdint>

namespace tp::bridge {

class ClockOffsetEstimator {
 public:
  static constexpr int kWindow = 8;
  static constexpr double kDriftPpm = 100.0;  // allowance for two free-running clocks [1e-6]

  // One pong: the peer's send time (its wall clock), the local receive time (wall clock) [us since
  // the Unix epoch] and the measured round trip [us] (>= 0). Samples with a negative or
  // non-finite round trip are ignored.
  void AddPong(int64_t peer_send_utime, int64_t local_receive_utime, double rtt_us);

  bool valid() const { return count_ > 0; }
  // Peer clock minus local clock [us], and its uncertainty (half width of the bound) at local
  // time now_utime [us]; 0 and infinity before the first sample.
  double offset_us() const;
  double uncertainty_us(int64_t now_utime) const;

 private:
  struct Sample {
    double offset_us = 0, rtt_us = 0;
    int64_t utime = 0;
  };
  std::array<Sample, kWindow> samples_{};
  int count_ = 0, next_ = 0;
  const Sample* Best() const;
};

}  // namespace tp::bridge
