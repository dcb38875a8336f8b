#include "common/lcmreflect/stream.hpp"

#include "common/lcmreflect/value.hpp"

namespace tp::lcmreflect {

bool StreamTracker::Add(const TypeRegistry& types, const void* data, size_t size) {
  const uint64_t fp = ReadFingerprint(data, size).value_or(0);
  const bool changed = !started_ || fp != fingerprint_;
  if (changed) {
    started_ = true;
    fingerprint_ = fp;
    type_ = types.FindByFingerprint(fp);
    has_seq_ = false;
  }
  if (!type_) return changed;
  if (!Check(types, data, size).ok()) {
    ++errors_;
    return changed;
  }
  if (const auto seq = ReadLeadingInteger(*type_, "seq", data, size)) {
    if (has_seq_ && *seq > last_seq_ + 1) lost_ += *seq - last_seq_ - 1;
    if (has_seq_ && *seq <= last_seq_) ++reordered_;
    has_seq_ = true;
    last_seq_ = *seq;
  }
  return changed;
}

}  // namespace tp::lcmreflect
