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
    last_seq_.clear();
    publisher_member_ = nullptr;
    for (const char* name : kPublisherMembers) {
      if (!type_ || publisher_member_) break;
      for (const Member& m : type_->members)
        if (m.name == name && m.type == Primitive::kString && m.dims.empty()) publisher_member_ = name;
    }
  }
  if (!type_) return changed;
  if (!Check(types, data, size).ok()) {
    ++errors_;
    return changed;
  }
  const auto seq = ReadLeadingInteger(*type_, "seq", data, size);
  if (!seq) return changed;
  std::string publisher;
  if (publisher_member_) publisher = ReadLeadingString(*type_, publisher_member_, data, size).value_or("");
  auto it = last_seq_.find(publisher);
  if (it == last_seq_.end()) {
    if (last_seq_.size() >= kMaxPublishers) publisher.clear();  // the rest share the "" count
    it = last_seq_.find(publisher);
    if (it == last_seq_.end()) {
      last_seq_.emplace(std::move(publisher), *seq);
      return changed;
    }
  }
  if (*seq > it->second + 1) lost_ += *seq - it->second - 1;
  if (*seq <= it->second) ++reordered_;
  it->second = *seq;
  return changed;
}

}  // namespace tp::lcmreflect
