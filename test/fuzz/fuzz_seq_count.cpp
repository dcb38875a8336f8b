// The subscribers' order logic (SeqOrder and SeqOrderMany in common/runtime/messages.hpp), fed
// any (instance, seq, time step) records: 1 byte picks the instance among five values (the int64
// extremes included), 1 byte the time step in 10 ms, 8 bytes the seq. An independent model in
// unsigned 128-bit arithmetic decides every verdict and counter: within an instance a seq must
// rise (lost is the sum of the gaps, saturating at INT64_MAX); a newer instance takes over; an
// older one only after more than kInstanceTakeoverS of silence of the current one. The
// many-publisher order must accept exactly the messages that rise within their own instance.
// UBSan (tools/tp fuzz) catches any signed overflow on the way.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>

#include "common/runtime/messages.hpp"

namespace {

constexpr int64_t kInstances[] = {INT64_MIN, -1, 7, 1'700'000'000'000'000, INT64_MAX};

struct Model {
  bool has = false;
  int64_t instance = 0, last = 0;
  double heard = 0;
  unsigned __int128 lost = 0;
  int64_t reordered = 0, restarts = 0;
  bool Take(int64_t inst, int64_t seq, double t) {
    const bool takeover = has && (inst > instance || (inst < instance && t - heard > tp::kInstanceTakeoverS));
    if (!has || takeover) {
      restarts += has ? 1 : 0;
      has = true, instance = inst, last = seq, heard = t;
      return true;
    }
    if (inst != instance || seq <= last) return ++reordered, false;
    lost += static_cast<unsigned __int128>(static_cast<uint64_t>(seq) - static_cast<uint64_t>(last) - 1);
    last = seq, heard = t;
    return true;
  }
};

int64_t Saturated(unsigned __int128 v) { return v > INT64_MAX ? INT64_MAX : static_cast<int64_t>(v); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tp::SeqOrder one;
  tp::SeqOrderMany many;
  tp::RxCounters c_one, c_many;
  Model model;
  std::map<int64_t, int64_t> last_of;  // the many-publisher model: last accepted seq per instance
  double t = 0;
  for (size_t at = 0; at + 10 <= size; at += 10) {
    const int64_t inst = kInstances[data[at] % 5];
    t += 0.01 * data[at + 1];
    uint64_t u;
    std::memcpy(&u, data + at + 2, 8);
    const int64_t seq = static_cast<int64_t>(u);
    if (one.Take(inst, seq, t, &c_one) != model.Take(inst, seq, t)) std::abort();
    auto it = last_of.find(inst);
    const bool rises = it == last_of.end() || seq > it->second;
    if (rises) last_of[inst] = seq;
    if (many.Take(inst, seq, t, &c_many) != rises) std::abort();
  }
  if (c_one.lost != Saturated(model.lost) || c_one.reordered != model.reordered || c_one.restarts != model.restarts)
    std::abort();
  return 0;
}
