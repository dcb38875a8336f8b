#pragma once
// Per-channel bookkeeping shared by tp-spy (live) and tp-log info (from a log): the type from the
// latest fingerprint, payloads of a known type that do not decode, and seq gaps.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "common/lcmreflect/schema.hpp"

namespace tp::lcmreflect {

// Channels of bus self-tests: LCM's own (LCM_SELF_TEST, sent by every udpm process at start) and
// tp::MakeLcmBus's (TP_SELFTEST_*). Plumbing, not traffic: tp-spy hides and tp-log skips them.
inline bool IsBusSelfTestChannel(std::string_view channel) {
  return channel == "LCM_SELF_TEST" || channel.substr(0, 12) == "TP_SELFTEST_";
}

// Seq gaps are counted per publisher: several processes publish on one channel with their own seq
// (TP_HEARTBEAT, TP_ESTOP, BRIDGE_STATS). A message's publisher is the value of its first leading
// string member named in kPublisherMembers ("process", "source"), so the count needs no decode;
// a type without one has one publisher. At most kMaxPublishers are told apart per channel (the
// rest share one count), so garbage names cannot grow memory without bound.
inline constexpr const char* kPublisherMembers[] = {"process", "source"};
inline constexpr size_t kMaxPublishers = 256;

class StreamTracker {
 public:
  // Accounts for one message of the channel. Returns true when its fingerprint differs from the
  // previous message's (first message included): the seq counts restart for the new type.
  bool Add(const TypeRegistry& types, const void* data, size_t size);

  uint64_t fingerprint() const { return fingerprint_; }
  const StructDef* type() const { return type_; }   // nullptr: unknown fingerprint
  int64_t lost() const { return lost_; }            // seq values skipped (seq jumped forward)
  int64_t reordered() const { return reordered_; }  // seq did not increase (restart, reorder)
  int64_t errors() const { return errors_; }        // known fingerprint, payload does not decode
  size_t publishers() const { return last_seq_.size(); }   // told apart by seq (see above)

 private:
  bool started_ = false;
  uint64_t fingerprint_ = 0;
  const StructDef* type_ = nullptr;
  const char* publisher_member_ = nullptr;  // of type_, or nullptr
  std::map<std::string, int64_t, std::less<>> last_seq_;   // publisher -> its latest seq
  int64_t lost_ = 0, reordered_ = 0, errors_ = 0;
};

}  // namespace tp::lcmreflect
