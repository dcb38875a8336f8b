#pragma once
// Typed publish/subscribe over a Bus, with seq stamping, latest-value semantics, validation and
// counting of accepted, rejected and lost (seq gap) messages.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"

namespace tp {

// Counters every subscriber keeps; summed into the heartbeat.
struct RxCounters {
  int64_t accepted = 0;    // decoded, validated, in order, stored
  int64_t rejected = 0;    // failed to decode or validation, or out of order (below)
  int64_t lost = 0;        // messages missing according to seq gaps
  int64_t reordered = 0;   // out of order: seq not above the last one of its publisher instance,
                           // or an older instance while the newer is heard (replays, late
                           // datagrams); rejected, and counted in `rejected` too
  int64_t restarts = 0;    // a new publisher instance took over the stream
};

// How long a publisher instance must be silent before an older instance may take the stream
// over (a publisher restarted while its host's clock stepped back).
constexpr double kInstanceTakeoverS = 1.0;

// The order of the messages of one publisher: (instance, seq), where instance is the
// publisher's start time and seq counts its messages. A seq at or below the last one of the same
// instance is rejected (a replay of a captured message, or a datagram overtaken on the way); a
// newer instance is the publisher restarted and takes over; an older instance is rejected while
// the newer one is heard within kInstanceTakeoverS, so a hostile instance far in the future
// blocks the stream only as long as it is sent. Any int64 values are safe: nothing overflows,
// the counters saturate.
struct SeqOrder {
  bool has = false;
  int64_t instance = 0;
  int64_t last = 0;
  double heard_s = -INFINITY;
  // Returns true when the message is to be accepted; counts into *c (lost, reordered, restarts).
  bool Take(int64_t msg_instance, int64_t seq, double t_s, RxCounters* c);
};

// SeqOrder for a channel with several publishers (heartbeats, tools): one order per instance,
// for up to kStreams at once (the least recently heard is forgotten beyond that). Without one
// publisher per channel an older instance cannot be told from another publisher, so only seq
// going backwards within an instance is rejected.
class SeqOrderMany {
 public:
  static constexpr int kStreams = 32;
  bool Take(int64_t msg_instance, int64_t seq, double t_s, RxCounters* c);

 private:
  SeqOrder& Slot(int64_t msg_instance);
  SeqOrder streams_[kStreams];
};

// Whether a channel has one publisher (the default: its streams are ordered by SeqOrder) or
// several (SeqOrderMany).
enum class Publishers { kOne, kMany };

// The order check a subscriber applies, one of the two above.
class InOrder {
 public:
  explicit InOrder(Publishers p) : many_(p == Publishers::kMany) {}
  bool Take(int64_t msg_instance, int64_t seq, double t_s, RxCounters* c) {
    return many_ ? many_order_.Take(msg_instance, seq, t_s, c) : one_.Take(msg_instance, seq, t_s, c);
  }

 private:
  bool many_;
  SeqOrder one_;
  SeqOrderMany many_order_;
};

// A new publisher instance: the wall-clock time in us, strictly increasing within the process
// (two publishers made in the same microsecond get different instances).
int64_t NewPublisherInstance();

// Publishes messages of type Msg on one channel; stamps `utime` (now), `seq` (+1 per message) and
// `instance` (this publisher's start, NewPublisherInstance).
template <class Msg>
class Publisher {
 public:
  Publisher(Bus& bus, std::string channel)
      : bus_(&bus), channel_(std::move(channel)), instance_(NewPublisherInstance()) {
    buffer_.reserve(1024);
  }
  // Stamps msg.utime, msg.seq and msg.instance and publishes it. Returns false if encoding or
  // sending failed.
  bool Publish(Msg& msg) {
    msg.utime = NowUtime();
    msg.seq = next_seq_++;
    msg.instance = instance_;
    return PublishAsIs(msg);
  }
  // Publishes without touching utime/seq/instance (replay, bridges, hostile-input tests).
  bool PublishAsIs(const Msg& msg) {
    const int n = msg.getEncodedSize();
    if (n < 0) return false;
    if (static_cast<int>(buffer_.size()) < n) buffer_.resize(n);
    if (msg.encode(buffer_.data(), 0, n) != n) return false;
    return bus_->Publish(channel_, buffer_.data(), n);
  }
  const std::string& channel() const { return channel_; }
  int64_t next_seq() const { return next_seq_; }
  int64_t instance() const { return instance_; }

 private:
  Bus* bus_;
  std::string channel_;
  std::vector<uint8_t> buffer_;
  int64_t instance_;
  int64_t next_seq_ = 0;
};

// A received message with its receive time.
template <class Msg>
struct Sample {
  Msg msg;
  double receive_time_s = 0;  // MonotonicSeconds() at receipt
  double Age(double now_s) const { return now_s - receive_time_s; }
};

// The reject reason of a message out of order (SeqOrder).
inline constexpr const char* kOutOfOrder = "out of order: seq not newer than the last of its publisher instance";

// Validation hook: return an empty string to accept, or a reason to reject.
template <class Msg>
using Validator = std::function<std::string(const Msg&)>;

// Decodes and validates one message; returns "" when accepted, else the reason. Never throws:
// a decoder exception (hostile input) is a rejection like any other.
template <class Msg>
std::string DecodeAndValidate(const void* data, int size, const Validator<Msg>& validator, Msg* msg) {
  try {
    if (msg->decode(data, 0, size) != size) return "decode failed (wrong type or truncated)";
    return validator ? validator(*msg) : std::string();
  } catch (const std::exception& e) {
    return std::string("decode failed: ") + e.what();
  }
}

// Keeps the latest valid message of one channel. Thread-safe: the bus thread writes, the control
// loop reads. Messages out of order (InOrder) are rejected; seq gaps are counted as lost.
template <class Msg>
class Subscriber {
 public:
  Subscriber(Bus& bus, std::string channel, Validator<Msg> validator = {},
             Publishers publishers = Publishers::kOne)
      : bus_(&bus), channel_(std::move(channel)), validator_(std::move(validator)), order_(publishers) {
    id_ = bus_->Subscribe(channel_, [this](const std::string&, const void* data, int size,
                                           double t) { OnRaw(data, size, t); });
  }
  ~Subscriber() { bus_->Unsubscribe(id_); }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  // The latest accepted message, if any arrived.
  std::optional<Sample<Msg>> Latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!has_) return std::nullopt;
    return latest_;
  }
  // Copies the latest message into `out` without allocation for fixed-size types. Returns false
  // if none has arrived.
  bool Get(Sample<Msg>* out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!has_) return false;
    *out = latest_;
    return true;
  }
  // Age of the latest message at monotonic time now_s; +infinity when none arrived.
  double Age(double now_s) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return has_ ? now_s - latest_.receive_time_s : INFINITY;
  }
  // True if a message arrived within max_age_s of now_s.
  bool Fresh(double now_s, double max_age_s) const { return Age(now_s) <= max_age_s; }
  RxCounters counters() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counters_;
  }
  const std::string& last_reject_reason() const { return last_reject_; }
  const std::string& channel() const { return channel_; }
  // Optional callback run on the bus thread for every accepted message (after it is stored).
  void OnMessage(std::function<void(const Sample<Msg>&)> cb) {
    std::lock_guard<std::mutex> lock(mutex_);
    callback_ = std::move(cb);
  }

 private:
  void OnRaw(const void* data, int size, double t) {
    Msg msg;
    std::string reason = DecodeAndValidate(data, size, validator_, &msg);
    std::function<void(const Sample<Msg>&)> cb;
    Sample<Msg> copy;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (reason.empty() && !order_.Take(msg.instance, msg.seq, t, &counters_)) reason = kOutOfOrder;
      if (!reason.empty()) {
        ++counters_.rejected;
        last_reject_ = reason;
        return;
      }
      ++counters_.accepted;
      latest_.msg = std::move(msg);
      latest_.receive_time_s = t;
      has_ = true;
      if (callback_) {
        cb = callback_;
        copy = latest_;
      }
    }
    if (cb) cb(copy);
  }

  Bus* bus_;
  std::string channel_;
  Validator<Msg> validator_;
  int id_ = -1;
  mutable std::mutex mutex_;
  Sample<Msg> latest_{};
  bool has_ = false;
  InOrder order_;
  RxCounters counters_;
  std::string last_reject_;
  std::function<void(const Sample<Msg>&)> callback_;
};

// Keeps every valid message of one channel in a bounded FIFO (for streams where each message
// matters, like CAN frames). When full, the oldest message is dropped and counted as lost.
template <class Msg>
class QueueSubscriber {
 public:
  QueueSubscriber(Bus& bus, std::string channel, size_t capacity, Validator<Msg> validator = {},
                  Publishers publishers = Publishers::kOne)
      : bus_(&bus), channel_(std::move(channel)), capacity_(capacity),
        validator_(std::move(validator)), order_(publishers) {
    id_ = bus_->Subscribe(channel_, [this](const std::string&, const void* data, int size,
                                           double t) { OnRaw(data, size, t); });
  }
  ~QueueSubscriber() { bus_->Unsubscribe(id_); }
  QueueSubscriber(const QueueSubscriber&) = delete;
  QueueSubscriber& operator=(const QueueSubscriber&) = delete;

  // Moves all queued samples into *out (appending). Returns how many.
  size_t Drain(std::vector<Sample<Msg>>* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    const size_t n = queue_.size();
    for (auto& s : queue_) out->push_back(std::move(s));
    queue_.clear();
    return n;
  }
  RxCounters counters() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counters_;
  }
  double last_receive_time_s() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_t_;
  }

 private:
  void OnRaw(const void* data, int size, double t) {
    Msg msg;
    const std::string reason = DecodeAndValidate(data, size, validator_, &msg);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!reason.empty() || !order_.Take(msg.instance, msg.seq, t, &counters_)) {
      ++counters_.rejected;
      return;
    }
    ++counters_.accepted;
    last_t_ = t;
    if (queue_.size() >= capacity_) {
      queue_.pop_front();
      ++counters_.lost;
    }
    queue_.push_back(Sample<Msg>{std::move(msg), t});
  }

  Bus* bus_;
  std::string channel_;
  size_t capacity_;
  Validator<Msg> validator_;
  int id_ = -1;
  mutable std::mutex mutex_;
  std::deque<Sample<Msg>> queue_;
  InOrder order_;
  double last_t_ = -INFINITY;
  RxCounters counters_;
};

// Validation helpers.
template <class T, size_t N>
bool AllFinite(const T (&a)[N]) {
  for (size_t i = 0; i < N; ++i)
    if (!std::isfinite(a[i])) return false;
  return true;
}
inline bool AllFinite(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace tp
