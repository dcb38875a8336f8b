// The subscriber's sequence logic (SeqCount in common/runtime/messages.hpp), fed any int64 seq
// values (8 bytes each, hostile extremes included) through a Subscriber on an in-memory bus. An
// independent model in unsigned 128-bit arithmetic decides every counter: lost is the sum of the
// gaps of increasing steps (saturating at INT64_MAX), reordered the number of steps that did not
// increase, accepted the number of messages; the latest message is always the last one fed.
// UBSan (tools/tp fuzz) catches any signed overflow on the way.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "common/runtime/bus.hpp"
#include "common/runtime/messages.hpp"
#include "tp/wrench_t.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tp::MemoryBus bus;
  tp::Subscriber<tp::wrench_t> sub(bus, "W");
  tp::Publisher<tp::wrench_t> pub(bus, "W");
  unsigned __int128 lost = 0;
  int64_t reordered = 0, n = 0, last = 0;
  for (size_t at = 0; at + 8 <= size && n < 256; at += 8, ++n) {
    uint64_t u;
    std::memcpy(&u, data + at, 8);
    const int64_t seq = static_cast<int64_t>(u);
    if (n > 0 && seq > last) lost += static_cast<unsigned __int128>(static_cast<uint64_t>(seq) - static_cast<uint64_t>(last) - 1);
    if (n > 0 && seq <= last) ++reordered;
    last = seq;
    tp::wrench_t m{};
    m.seq = seq;
    m.force[0] = static_cast<double>(n);
    pub.PublishAsIs(m);
    bus.HandleAll();
  }
  const tp::RxCounters c = sub.counters();
  const int64_t lost_model = lost > INT64_MAX ? INT64_MAX : static_cast<int64_t>(lost);
  if (c.accepted != n || c.rejected != 0 || c.reordered != reordered || c.lost != lost_model) std::abort();
  if (n > 0) {
    const auto latest = sub.Latest();
    if (!latest || latest->msg.seq != last || latest->msg.force[0] != static_cast<double>(n - 1)) std::abort();
  }
  return 0;
}
