#include "tools/bridge/seq_tracker.hpp"

namespace tp::bridge {

SeqTracker::Result SeqTracker::Observe(uint64_t seq) {
  if (!started_) {
    started_ = true;
    first_ = highest_ = seq;
    seen_.reset();
    seen_.set(seq % kWindow);
    return Result::kNew;
  }
  if (seq > highest_) {
    const uint64_t gap = seq - highest_ - 1;
    if (gap >= kMaxJump) return Result::kJump;
    if (gap >= static_cast<uint64_t>(kWindow)) {
      seen_.reset();
    } else {
      for (uint64_t s = highest_ + 1; s < seq; ++s) seen_.reset(s % kWindow);
    }
    lost_ += static_cast<int64_t>(gap);
    highest_ = seq;
    seen_.set(seq % kWindow);
    return Result::kNew;
  }
  if (highest_ - seq >= static_cast<uint64_t>(kWindow)) {
    ++reordered_;
    return Result::kTooOld;
  }
  if (seen_.test(seq % kWindow)) {
    ++duplicates_;
    return Result::kDuplicate;
  }
  seen_.set(seq % kWindow);
  ++reordered_;
  if (seq > first_) --lost_;  // below the first one seen it was never counted as lost
  return Result::kLate;
}

}  // namespace tp::bridge
