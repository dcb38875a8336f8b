// The real bus: LCM (udpm multicast, or any URL LCM supports).
#include <poll.h>

#include <atomic>
#include <map>
#include <mutex>
#include <stdexcept>
#include <lcm/lcm-cpp.hpp>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"

namespace tp {
namespace {

class LcmBus final : public Bus {
 public:
  explicit LcmBus(const std::string& url) : url_(url), lcm_(url) {
    if (!lcm_.good()) {
      throw std::runtime_error(FixHint("cannot open LCM on " + url_));
    }
  }
  ~LcmBus() override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, sub] : subs_) lcm_.unsubscribe(sub.subscription);
    subs_.clear();
  }
  bool Publish(const std::string& channel, const void* data, int size) override {
    return lcm_.publish(channel, data, static_cast<unsigned>(size)) == 0;
  }
  int Subscribe(const std::string& regex, RawHandler handler) override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    const int id = next_id_++;
    auto& entry = subs_[id];
    entry.handler = std::move(handler);
    RawHandler* h = &entry.handler;
    entry.subscription = lcm_.subscribeFunction(
        regex,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, RawHandler* handler) {
          (*handler)(channel, rbuf->data, static_cast<int>(rbuf->data_size), MonotonicSeconds());
        },
        h);
    entry.subscription->setQueueCapacity(1000);
    return id;
  }
  // Waits for a dispatch in progress on the bus thread: once this returns, the handler is not
  // running and never runs again (the handler's captures may be destroyed right after).
  void Unsubscribe(int id) override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = subs_.find(id);
    if (it == subs_.end()) return;
    lcm_.unsubscribe(it->second.subscription);
    subs_.erase(it);
  }
  int Handle(int timeout_ms) override {
    const int fd = lcm_.getFileno();
    pollfd pfd{fd, POLLIN, 0};
    const int r = poll(&pfd, 1, timeout_ms);
    if (r < 0) return -1;
    if (r == 0) return 0;
    int n = 0;
    // Drain everything already queued without blocking again.
    do {
      std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
      if (lcm_.handle() != 0) return n > 0 ? n : -1;
      ++n;
      pfd.revents = 0;
    } while (poll(&pfd, 1, 0) > 0 && n < 10000);
    return n;
  }
  std::string url() const override { return url_; }

  static std::string FixHint(const std::string& what) {
    return what +
           ": multicast is unusable on this host. Fix: `sudo ip link set lo multicast on && "
           "sudo ip route add 224.0.0.0/4 dev lo` (one machine, ttl=0) or add a multicast route on "
           "your LAN interface (`sudo ip route add 224.0.0.0/4 dev eth0`), and allow UDP port of the "
           "URL through the firewall; or set TP_LCM_URL / --lcm-url to a working URL";
  }

 private:
  struct Entry {
    RawHandler handler;
    lcm::Subscription* subscription = nullptr;
  };
  std::string url_;
  lcm::LCM lcm_;
  std::mutex mutex_;
  // Held while handlers run (recursive: a handler may subscribe or unsubscribe others).
  std::recursive_mutex dispatch_mutex_;
  std::map<int, Entry> subs_;
  int next_id_ = 1;
};

void SelfTest(Bus& bus) {
  const std::string channel = "TP_SELFTEST_" + std::to_string(::getpid()) + "_" +
                              std::to_string(NowUtime());
  std::atomic<bool> got{false};
  const int id = bus.Subscribe(channel, [&](const std::string&, const void*, int, double) {
    got.store(true);
  });
  const uint8_t probe[4] = {'p', 'i', 'n', 'g'};
  const double deadline = MonotonicSeconds() + 1.0;
  double next_send = 0;
  while (!got.load() && MonotonicSeconds() < deadline) {
    if (MonotonicSeconds() >= next_send) {
      bus.Publish(channel, probe, sizeof(probe));
      next_send = MonotonicSeconds() + 0.1;
    }
    bus.Handle(20);
  }
  bus.Unsubscribe(id);
  if (!got.load()) {
    throw std::runtime_error(
        LcmBus::FixHint("LCM self-test on " + bus.url() + " received nothing back"));
  }
}

}  // namespace

std::unique_ptr<Bus> MakeLcmBus(const std::string& url, bool self_test) {
  auto bus = std::make_unique<LcmBus>(url);
  if (self_test && url.rfind("udpm://", 0) == 0) SelfTest(*bus);
  return bus;
}

}  // namespace tp
