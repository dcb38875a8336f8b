#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <regex>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"

namespace tp {

struct MemoryBus::Medium {
  struct Message {
    std::string channel;
    std::vector<uint8_t> data;
    double time_s;
  };
  struct Sub {
    int endpoint;
    std::regex regex;
    std::shared_ptr<RawHandler> handler;
  };
  std::mutex mutex;
  std::condition_variable cv;
  std::map<int, std::deque<Message>> queues;  // per endpoint
  std::map<int, Sub> subs;
  int next_sub = 1;
  int next_endpoint = 1;
};

MemoryBus::MemoryBus() : MemoryBus(std::make_shared<Medium>()) {}

MemoryBus::MemoryBus(std::shared_ptr<Medium> medium) : medium_(std::move(medium)) {
  std::lock_guard<std::mutex> lock(medium_->mutex);
  endpoint_ = medium_->next_endpoint++;
  medium_->queues[endpoint_];
}

MemoryBus::~MemoryBus() {
  std::lock_guard<std::mutex> lock(medium_->mutex);
  for (auto it = medium_->subs.begin(); it != medium_->subs.end();) {
    it = it->second.endpoint == endpoint_ ? medium_->subs.erase(it) : std::next(it);
  }
  medium_->queues.erase(endpoint_);
}

bool MemoryBus::Publish(const std::string& channel, const void* data, int size) {
  if (size < 0) return false;
  const auto* bytes = static_cast<const uint8_t*>(data);
  std::lock_guard<std::mutex> lock(medium_->mutex);
  // Like a multicast group: every endpoint gets its own copy, including the sender's.
  for (auto& [endpoint, queue] : medium_->queues) {
    queue.push_back({channel, std::vector<uint8_t>(bytes, bytes + size), MonotonicSeconds()});
  }
  medium_->cv.notify_all();
  return true;
}

int MemoryBus::Subscribe(const std::string& channel_regex, RawHandler handler) {
  std::lock_guard<std::mutex> lock(medium_->mutex);
  const int id = medium_->next_sub++;
  medium_->subs[id] = {endpoint_, std::regex(channel_regex, std::regex::extended),
                       std::make_shared<RawHandler>(std::move(handler))};
  return id;
}

void MemoryBus::Unsubscribe(int id) {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);  // waits for a running handler
  std::lock_guard<std::mutex> lock(medium_->mutex);
  medium_->subs.erase(id);
}

int MemoryBus::Handle(int timeout_ms) {
  std::deque<Medium::Message> batch;
  {
    std::unique_lock<std::mutex> lock(medium_->mutex);
    auto& queue = medium_->queues[endpoint_];
    // No wait at all for timeout 0: a zero-timeout condition wait still sleeps in the kernel
    // (timer slack, ~50-150 us), which made every HandleAll() that slow.
    if (timeout_ms > 0) {
      medium_->cv.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                           [&] { return !queue.empty(); });
    }
    batch.swap(queue);
  }
  int n = 0;
  for (auto& m : batch) {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    std::vector<std::pair<int, std::shared_ptr<RawHandler>>> handlers;
    {
      std::lock_guard<std::mutex> lock(medium_->mutex);
      for (auto& [id, sub] : medium_->subs) {
        if (sub.endpoint == endpoint_ && std::regex_match(m.channel, sub.regex)) {
          handlers.emplace_back(id, sub.handler);
        }
      }
    }
    for (auto& [id, h] : handlers) {
      {
        // A handler earlier in this message may have unsubscribed this one.
        std::lock_guard<std::mutex> lock(medium_->mutex);
        if (medium_->subs.count(id) == 0) continue;
      }
      (*h)(m.channel, m.data.data(), static_cast<int>(m.data.size()), m.time_s);
    }
    ++n;
  }
  return n;
}

int MemoryBus::HandleAll() {
  int total = 0;
  for (int n; (n = Handle(0)) > 0;) total += n;
  return total;
}

}  // namespace tp
