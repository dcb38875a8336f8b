#include "tools/bridge/clock_offset.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tp::bridge {

void ClockOffsetEstimator::AddPong(int64_t peer_send_utime, int64_t local_receive_utime,
                                   double rtt_us) {
  if (!std::isfinite(rtt_us) || rtt_us < 0) return;
  Sample& s = samples_[next_];
  s.offset_us = static_cast<double>(peer_send_utime - local_receive_utime) + 0.5 * rtt_us;
  s.rtt_us = rtt_us;
  s.utime = local_receive_utime;
  next_ = (next_ + 1) % kWindow;
  if (count_ < kWindow) ++count_;
}

const ClockOffsetEstimator::Sample* ClockOffsetEstimator::Best() const {
  const Sample* best = nullptr;
  for (int i = 0; i < count_; ++i)
    if (best == nullptr || samples_[i].rtt_us < best->rtt_us) best = &samples_[i];
  return best;
}

double ClockOffsetEstimator::offset_us() const {
  const Sample* b = Best();
  return b ? b->offset_us : 0.0;
}

double ClockOffsetEstimator::uncertainty_us(int64_t now_utime) const {
  const Sample* b = Best();
  if (!b) return std::numeric_limits<double>::infinity();
  const double since_us = static_cast<double>(std::max<int64_t>(0, now_utime - b->utime));
  return 0.5 * b->rtt_us + kDriftPpm * 1e-6 * since_us;
}

}  // namespace tp::bridge
