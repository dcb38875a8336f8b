// The LCM transport: the plain LCM bus and its self-test.
#include "common/runtime/lcm_bus.hpp"

#include <errno.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <stdexcept>

#include "common/runtime/clock.hpp"

namespace tp {

int BusPart::Handle(int timeout_ms) {
  pollfd pfd{Fileno(), POLLIN, 0};
  const int r = poll(&pfd, 1, timeout_ms);
  if (r < 0) return errno == EINTR ? 0 : -1;  // a signal (e.g. the stop request) is no error
  if (r == 0) return 0;
  return Drain();
}

LcmBus::LcmBus(const std::string& url) : url_(url), lcm_(url) {
  if (!lcm_.good()) {
    throw std::runtime_error(LcmFixHint("cannot open LCM on " + url_));
  }
}

LcmBus::~LcmBus() {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, sub] : subs_) lcm_.unsubscribe(sub.subscription);
  subs_.clear();
}

bool LcmBus::Publish(const std::string& channel, const void* data, int size) {
  return lcm_.publish(channel, data, static_cast<unsigned>(size)) == 0;
}

int LcmBus::Subscribe(const std::string& regex, RawHandler handler) {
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

void LcmBus::Unsubscribe(int id) {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = subs_.find(id);
  if (it == subs_.end()) return;
  lcm_.unsubscribe(it->second.subscription);
  subs_.erase(it);
}

int LcmBus::Fileno() { return lcm_.getFileno(); }

int LcmBus::Drain() {
  pollfd pfd{Fileno(), POLLIN, 0};
  int n = 0;
  do {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    if (lcm_.handle() != 0) return n > 0 ? n : -1;
    ++n;
    pfd.revents = 0;
  } while (n < kMaxDrain && poll(&pfd, 1, 0) > 0);
  return n;
}

std::string LcmFixHint(const std::string& what) {
  return what +
         ": multicast is unusable on this host. Fix: `sudo ip link set lo multicast on && "
         "sudo ip route add 224.0.0.0/4 dev lo` (one machine, ttl=0) or add a multicast route on "
         "your LAN interface (`sudo ip route add 224.0.0.0/4 dev eth0`), and allow UDP port of the "
         "URL through the firewall; or set TP_LCM_URL / --lcm-url to a working URL";
}

void LcmSelfTest(Bus& bus) {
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
        LcmFixHint("LCM self-test on " + bus.url() + " received nothing back"));
  }
}

bool IsLiteralChannel(const std::string& regex) {
  for (char c : regex) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '/')) return false;
  }
  return !regex.empty();
}

std::regex CompileChannelPattern(const std::string& regex, const std::string& url) {
  try {
    return std::regex(regex, std::regex::extended);
  } catch (const std::regex_error& e) {
    throw std::invalid_argument("channel pattern '" + regex + "' on " + url +
                                " is not a POSIX extended regular expression (" + e.what() +
                                "); fix the pattern (e.g. 'HAPTIC_.*')");
  }
}

}  // namespace tp
