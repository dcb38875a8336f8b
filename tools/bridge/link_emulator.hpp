#pragma once
// Link emulation for tests where `tc netem` is not available: added delay, jitter and loss on the
// datagrams a bridge sends. Thread-safe.
#include <cstdint>
#include <functional>
#include <mutex>
#include <queue>
#include <random>
#include <vector>

#include "tools/bridge/bridge_config.hpp"

namespace tp::bridge {

class LinkEmulator {
 public:
  static constexpr size_t kMaxQueued = 65536;  // datagrams in flight; beyond this they are dropped

  explicit LinkEmulator(const EmulationConfig& config);

  // Takes a datagram sent at monotonic time now_s. Returns false if the emulated loss (or a full
  // queue) dropped it; otherwise it is released by Release() once its delay has passed.
  bool Submit(const uint8_t* data, int size, double now_s);
  // Passes every datagram whose release time is <= now_s to `send`, earliest first. With jitter,
  // a later datagram may overtake an earlier one (as with netem). Returns how many.
  int Release(double now_s, const std::function<void(const uint8_t*, int)>& send);

  size_t queued() const;
  int64_t lost() const;         // dropped by the emulated loss
  int64_t overflowed() const;   // dropped because kMaxQueued were in flight

 private:
  struct Item {
    double release_s;
    uint64_t order;
    std::vector<uint8_t> data;
    bool operator>(const Item& o) const {
      return release_s != o.release_s ? release_s > o.release_s : order > o.order;
    }
  };
  EmulationConfig config_;
  mutable std::mutex mutex_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue_;
  std::vector<Item> due_;
  uint64_t next_order_ = 0;
  int64_t lost_ = 0, overflowed_ = 0;
};

}  // namespace tp::bridge
