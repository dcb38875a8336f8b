#include "common/runtime/messages.hpp"

#include <atomic>

namespace tp {
namespace {

void SaturatingAdd(int64_t* counter, uint64_t n) {
  const uint64_t room = static_cast<uint64_t>(INT64_MAX - *counter);
  *counter += static_cast<int64_t>(n < room ? n : room);
}

void Start(SeqOrder* o, int64_t instance, int64_t seq, double t_s) {
  o->has = true;
  o->instance = instance;
  o->last = seq;
  o->heard_s = t_s;
}

}  // namespace

bool SeqOrder::Take(int64_t msg_instance, int64_t seq, double t_s, RxCounters* c) {
  if (!has) {
    Start(this, msg_instance, seq, t_s);
    return true;
  }
  const bool takeover = msg_instance > instance || (msg_instance < instance && t_s - heard_s > kInstanceTakeoverS);
  if (takeover) {
    SaturatingAdd(&c->restarts, 1);
    Start(this, msg_instance, seq, t_s);
    return true;
  }
  if (msg_instance != instance || seq <= last) {
    SaturatingAdd(&c->reordered, 1);
    return false;
  }
  // seq > last: the gap is at most 2^64 - 1, computed without signed overflow.
  SaturatingAdd(&c->lost, static_cast<uint64_t>(seq) - static_cast<uint64_t>(last) - 1);
  last = seq;
  heard_s = t_s;
  return true;
}

SeqOrder& SeqOrderMany::Slot(int64_t msg_instance) {
  SeqOrder* oldest = &streams_[0];
  for (SeqOrder& s : streams_) {
    if (s.has && s.instance == msg_instance) return s;
    if (!s.has) return s;
    if (s.heard_s < oldest->heard_s) oldest = &s;
  }
  *oldest = SeqOrder{};
  return *oldest;
}

bool SeqOrderMany::Take(int64_t msg_instance, int64_t seq, double t_s, RxCounters* c) {
  return Slot(msg_instance).Take(msg_instance, seq, t_s, c);
}

int64_t NewPublisherInstance() {
  static std::atomic<int64_t> last{0};
  int64_t prev = last.load();
  int64_t next = 0;
  do {
    const int64_t now = NowUtime();
    next = now > prev ? now : prev + 1;
  } while (!last.compare_exchange_weak(prev, next));
  return next;
}

}  // namespace tp
