#include "common/can/can_bus.hpp"

#include <stdexcept>

#include "common/runtime/node.hpp"

namespace tp {

LcmCanBus::LcmCanBus(Bus& bus, const std::string& tx_channel, const std::string& rx_channel,
                     int queue_capacity)
    : pub_(bus, tx_channel),
      sub_(bus, rx_channel, static_cast<size_t>(queue_capacity),
           [](const can_frame_t& m) -> std::string {
             CanFrame f;
             const char* reason = FromLcm(m, &f);
             return reason ? reason : "";
           }),
      name_("lcm:" + tx_channel + ">" + rx_channel) {
  scratch_.reserve(static_cast<size_t>(queue_capacity));
}

bool LcmCanBus::Send(const CanFrame& f) {
  if (CheckCanFrame(f) != nullptr) {
    ++send_failed_;
    return false;
  }
  ToLcm(f, &msg_);
  if (!pub_.Publish(msg_)) {
    ++send_failed_;
    return false;
  }
  ++sent_;
  return true;
}

int LcmCanBus::Receive(CanFrame* out, int max) {
  if (next_ >= scratch_.size()) {
    scratch_.clear();
    next_ = 0;
    sub_.Drain(&scratch_);
  }
  int n = 0;
  while (n < max && next_ < scratch_.size()) {
    // Validated by the subscriber, so the conversion cannot fail here.
    if (FromLcm(scratch_[next_].msg, &out[n]) == nullptr) ++n;
    ++next_;
  }
  received_ += n;
  return n;
}

CanBusCounters LcmCanBus::counters() const {
  const RxCounters rx = sub_.counters();
  CanBusCounters c;
  c.sent = sent_;
  c.send_failed = send_failed_;
  c.received = received_;
  c.rx_rejected = rx.rejected;
  c.rx_lost = rx.lost;
  return c;
}

}  // namespace tp
