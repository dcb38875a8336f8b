#include "tools/bridge/link_emulator.hpp"

#include <algorithm>

namespace tp::bridge {

LinkEmulator::LinkEmulator(const EmulationConfig& config) : config_(config), rng_(config.seed) {}

bool LinkEmulator::Submit(const uint8_t* data, int size, double now_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Draw both numbers for every datagram so loss and jitter sequences do not depend on each other.
  const double u_loss = unit_(rng_);
  const double u_jitter = unit_(rng_);
  if (u_loss < config_.loss) {
    ++lost_;
    return false;
  }
  if (queue_.size() >= kMaxQueued) {
    ++overflowed_;
    return false;
  }
  const double delay_ms =
      std::max(0.0, config_.delay_ms + config_.jitter_ms * (2.0 * u_jitter - 1.0));
  queue_.push(Item{now_s + delay_ms * 1e-3, next_order_++, std::vector<uint8_t>(data, data + size)});
  return true;
}

int LinkEmulator::Release(double now_s, const std::function<void(const uint8_t*, int)>& send) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    while (!queue_.empty() && queue_.top().release_s <= now_s) {
      due_.push_back(std::move(const_cast<Item&>(queue_.top())));
      queue_.pop();
    }
  }
  // Sent outside the lock so Submit() from the bus thread never waits on the socket.
  for (const Item& item : due_) send(item.data.data(), static_cast<int>(item.data.size()));
  const int n = static_cast<int>(due_.size());
  due_.clear();
  return n;
}

size_t LinkEmulator::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}
int64_t LinkEmulator::lost() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lost_;
}
int64_t LinkEmulator::overflowed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return overflowed_;
}

}  // namespace tp::bridge
