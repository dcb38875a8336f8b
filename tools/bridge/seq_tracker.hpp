#pragma once
// Counts loss, reordering and duplicates of a stream of link sequence numbers.
#include <bitset>
#include <cstdint>

namespace tp::bridge {

class SeqTracker {
 public:
  static constexpr int kWindow = 1024;             // seqs remembered below the highest one
  static constexpr uint64_t kMaxJump = 1u << 20;   // a larger jump forward is rejected as corrupt

  enum class Result {
    kNew,        // higher than any before (gaps before it counted as lost)
    kLate,       // below the highest, not seen before: a gap filled (lost taken back, reordered);
                 // also a datagram older than the first one seen (it was never counted lost)
    kDuplicate,  // seen before
    kTooOld,     // more than kWindow below the highest: cannot tell, dropped (stays lost)
    kJump,       // more than kMaxJump above the highest: not accepted, nothing changes
  };

  Result Observe(uint64_t seq);
  // Forgets the stream (the sender restarted); counters keep their totals.
  void Reset() { started_ = false; }

  int64_t lost() const { return lost_; }
  int64_t reordered() const { return reordered_; }
  int64_t duplicates() const { return duplicates_; }

 private:
  bool started_ = false;
  uint64_t first_ = 0;
  uint64_t highest_ = 0;
  std::bitset<kWindow> seen_;  // bit seq % kWindow, valid for seq in (highest - kWindow, highest]
  int64_t lost_ = 0, reordered_ = 0, duplicates_ = 0;
};

}  // namespace tp::bridge
