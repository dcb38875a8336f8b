#pragma once
// A Bus for tests that never allocates on Publish: it counts publications per channel and keeps
// the last encoded message; Deliver() hands an encoded message to the subscribers of a channel
// (on the calling thread), as the bus thread would.
#include <map>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"

namespace tp::testutil {

class CaptureBus final : public Bus {
 public:
  bool Publish(const std::string& channel, const void* data, int size) override {
    for (Channel& c : channels_) {
      if (c.name == channel) {
        ++c.count;
        if (static_cast<int>(c.last.capacity()) >= size) {
          c.last.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + size);
        }
        return true;
      }
    }
    ++unknown_publications_;
    return true;
  }
  int Subscribe(const std::string& channel_regex, RawHandler handler) override {
    handlers_.push_back({channel_regex, std::move(handler)});
    return static_cast<int>(handlers_.size()) - 1;
  }
  void Unsubscribe(int id) override { handlers_[id].handler = nullptr; }
  int Handle(int) override { return 0; }
  std::string url() const override { return "capture://"; }

  // Channels to record must be declared before the cycles run (so Publish never allocates).
  void Record(const std::string& channel) {
    channels_.push_back({channel, 0, {}});
    channels_.back().last.reserve(4096);
  }
  int64_t count(const std::string& channel) const {
    for (const Channel& c : channels_) {
      if (c.name == channel) return c.count;
    }
    return 0;
  }
  template <class Msg>
  bool Last(const std::string& channel, Msg* out) const {
    for (const Channel& c : channels_) {
      if (c.name == channel && !c.last.empty()) {
        return out->decode(c.last.data(), 0, static_cast<int>(c.last.size())) > 0;
      }
    }
    return false;
  }
  // receive_time_s: the monotonic receive time the subscribers record (default: now).
  template <class Msg>
  void Deliver(const std::string& channel, const Msg& msg, double receive_time_s = -1) {
    if (receive_time_s < 0) receive_time_s = MonotonicSeconds();
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    for (Handler& h : handlers_) {
      if (h.handler && h.regex == channel) {
        h.handler(channel, buf.data(), static_cast<int>(buf.size()), receive_time_s);
      }
    }
  }
  int64_t unknown_publications() const { return unknown_publications_; }

 private:
  struct Handler {
    std::string regex;
    RawHandler handler;
  };
  struct Channel {
    std::string name;
    int64_t count;
    std::vector<uint8_t> last;
  };
  std::vector<Handler> handlers_;
  std::vector<Channel> channels_;
  int64_t unknown_publications_ = 0;
};

}  // namespace tp::testutil
