#pragma once
// Per-channel bookkeeping shared by tp-spy (live) and tp-log info (from a log): the type from the
// latest fingerprint, payloads of a known type that do not decode, and seq gaps.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/lcmreflect/schema.hpp"

namespace tp::lcmreflect {

// Channels of bus self-tests: LCM's own (LCM_SELF_TEST, sent by every udpm process at start) and
// tp::MakeLcmBus's (TP_SELFTEST_*). Plumbing, not traffic: tp-spy hides and tp-log skips them.
inline bool IsBusSelfTestChannel(std::string_view channel) {
  return channel == "LCM_SELF_TEST" || channel.substr(0, 12) == "TP_SELFTEST_";
}

class StreamTracker {
 public:
  // Accounts for one message of the channel. Returns true when its fingerprint differs from the
  // previous message's (first message included): the seq count restarts for the new type.
  bool Add(const TypeRegistry& types, const void* data, size_t size);

  uint64_t fingerprint() const { return fingerprint_; }
  const StructDef* type() const { return type_; }   // nullptr: unknown fingerprint
  int64_t lost() const { return lost_; }            // seq values skipped (seq jumped forward)
  int64_t reordered() const { return reordered_; }  // seq did not increase (restart, reorder)
  int64_t errors() const { return errors_; }        // known fingerprint, payload does not decode

 private:
  bool started_ = false;
  uint64_t fingerprint_ = 0;
  const StructDef* type_ = nullptr;
  bool has_seq_ = false;
  int64_t last_seq_ = 0;
  int64_t lost_ = 0, reordered_ = 0, errors_ = 0;
};

}  // namespace tp::lcmreflect
