// The real bus: LCM (udpm multicast, or any URL LCM supports).
#include <poll.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <map>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <thread>
#include <lcm/lcm-cpp.hpp>

#include "common/runtime/bus.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/node.hpp"

namespace tp {

// The high-rate point-to-point streams that get a lane of their own with lanes=1 (see LanedBus),
// named by the channel contract (node.hpp). The order fixes the ports: append, never reorder.
const std::vector<std::string>& LaneChannels() {
  static const std::vector<std::string> lanes = [] {
    using namespace channels;
    return std::vector<std::string>{
        HapticSensor("LEFT"),      HapticSensor("RIGHT"),     HapticCommand("LEFT"),
        HapticCommand("RIGHT"),    HapticState("LEFT"),       HapticState("RIGHT"),
        RemoteArmCommand("LEFT"),  RemoteArmCommand("RIGHT"), RemoteWrench("LEFT"),
        RemoteWrench("RIGHT"),     kRemoteState,              kPlatformState,
        kCanTx,                    kCanRx};
  }();
  return lanes;
}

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
    pollfd pfd{Fileno(), POLLIN, 0};
    const int r = poll(&pfd, 1, timeout_ms);
    if (r < 0) return -1;
    if (r == 0) return 0;
    return Drain();
  }
  // The descriptor that becomes readable when a message is queued (sets up LCM's receive side:
  // call it only on a bus that subscribes).
  int Fileno() { return lcm_.getFileno(); }
  // Dispatches what is already queued without blocking, at most kMaxDrain messages (a control
  // loop that dispatches its own bus between cycles is then held up by at most that many under a
  // flood; a bus thread just calls again). Returns the count, -1 on an error.
  static constexpr int kMaxDrain = 64;
  int Drain() {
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

// The URL split into the part LCM reads and our own `lanes` option.
struct ParsedUrl {
  std::string lcm_url;  // without lanes=...
  bool lanes = false;
  std::string address;  // udpm only
  int port = 0;
  std::string options;  // the remaining "k=v&k=v"
};

ParsedUrl ParseUrl(const std::string& url) {
  ParsedUrl p;
  const auto q = url.find('?');
  std::string base = url.substr(0, q);
  std::string kept;
  if (q != std::string::npos) {
    std::string rest = url.substr(q + 1);
    size_t start = 0;
    while (start <= rest.size()) {
      const size_t amp = std::min(rest.find('&', start), rest.size());
      const std::string opt = rest.substr(start, amp - start);
      if (opt.rfind("lanes=", 0) == 0) {
        const std::string v = opt.substr(6);
        if (v == "1" || v == "true") {
          p.lanes = true;
        } else if (v != "0" && v != "false") {
          throw std::invalid_argument("LCM URL " + url + ": lanes=" + v +
                                      " is not a boolean; write lanes=1 or lanes=0");
        }
      } else if (!opt.empty()) {
        kept += (kept.empty() ? "" : "&") + opt;
      }
      start = amp + 1;
    }
  }
  p.options = kept;
  p.lcm_url = base + (kept.empty() ? "" : "?" + kept);
  if (!p.lanes) return p;
  const std::string scheme = "udpm://";
  const auto colon = base.rfind(':');
  int port = -1;
  if (base.rfind(scheme, 0) == 0 && colon != std::string::npos && colon > scheme.size()) {
    try {
      size_t used = 0;
      port = std::stoi(base.substr(colon + 1), &used);
      if (used != base.size() - colon - 1) port = -1;
    } catch (const std::exception&) {
      port = -1;
    }
  }
  const int top = port + 1000 * static_cast<int>(LaneChannels().size());
  if (port <= 0 || top > 65535) {
    throw std::invalid_argument(
        "LCM URL " + url + ": lanes=1 needs a udpm://ADDRESS:PORT URL whose lanes fit below port "
        "65535 (they take PORT+1000 ... PORT+" + std::to_string(1000 * LaneChannels().size()) +
        "); use a udpm URL with a port below " +
        std::to_string(65535 - 1000 * static_cast<int>(LaneChannels().size())) + " or drop lanes=1");
  }
  p.address = base.substr(scheme.size(), colon - scheme.size());
  p.port = port;
  return p;
}

bool IsLiteralChannel(const std::string& regex) {
  for (char c : regex) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '/')) return false;
  }
  return !regex.empty();
}

// Lanes: each high-rate point-to-point stream on a multicast port of its own, so the kernel hands
// a packet only to the processes that subscribed to it (on one shared port every process wakes
// for every packet of the stack and throws most away). Channel i of LaneChannels() travels on
// PORT + 1000 * (i + 1); everything else on PORT. A subscription by a literal name listens on that
// channel's port alone; a pattern listens on PORT and on the lane of every lane channel it
// matches (tp-spy's ".*" hears everything).
class LanedBus final : public Bus {
 public:
  LanedBus(std::string url, const ParsedUrl& parsed) : url_(std::move(url)) {
    base_ = std::make_unique<LcmBus>(parsed.lcm_url);
    for (size_t i = 0; i < LaneChannels().size(); ++i) {
      const std::string lane_url = "udpm://" + parsed.address + ":" +
                                   std::to_string(parsed.port + 1000 * static_cast<int>(i + 1)) +
                                   (parsed.options.empty() ? "" : "?" + parsed.options);
      lanes_.push_back(std::make_unique<LcmBus>(lane_url));
      lane_of_[LaneChannels()[i]] = lanes_.back().get();
    }
  }
  ~LanedBus() override {
    // Unsubscribe before the buses go (each waits for its running handler).
    std::map<int, std::vector<std::pair<LcmBus*, int>>> subs;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      subs.swap(subs_);
    }
    for (auto& [id, parts] : subs) {
      for (auto& [bus, sub] : parts) bus->Unsubscribe(sub);
    }
  }
  bool Publish(const std::string& channel, const void* data, int size) override {
    auto it = lane_of_.find(channel);
    return (it == lane_of_.end() ? base_.get() : it->second)->Publish(channel, data, size);
  }
  int Subscribe(const std::string& regex, RawHandler handler) override {
    std::vector<LcmBus*> targets;
    if (IsLiteralChannel(regex)) {
      auto it = lane_of_.find(regex);
      targets.push_back(it == lane_of_.end() ? base_.get() : it->second);
    } else {
      targets.push_back(base_.get());
      std::regex re;
      try {
        re = std::regex(regex, std::regex::extended);
      } catch (const std::regex_error& e) {
        throw std::invalid_argument("channel pattern '" + regex + "' on " + url_ +
                                    " is not a POSIX extended regular expression (" + e.what() +
                                    "); fix the pattern (e.g. 'HAPTIC_.*')");
      }
      for (size_t i = 0; i < LaneChannels().size(); ++i) {
        if (std::regex_match(LaneChannels()[i], re)) targets.push_back(lanes_[i].get());
      }
    }
    auto shared = std::make_shared<RawHandler>(std::move(handler));
    std::vector<std::pair<LcmBus*, int>> parts;
    for (LcmBus* bus : targets) {
      parts.emplace_back(bus, bus->Subscribe(regex, [shared](const std::string& c, const void* d,
                                                             int n, double t) { (*shared)(c, d, n, t); }));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const int id = next_id_++;
    for (auto& [bus, sub] : parts) ++listeners_[bus];
    subs_[id] = std::move(parts);
    return id;
  }
  void Unsubscribe(int id) override {
    std::vector<std::pair<LcmBus*, int>> parts;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = subs_.find(id);
      if (it == subs_.end()) return;
      parts = std::move(it->second);
      subs_.erase(it);
      for (auto& [bus, sub] : parts) --listeners_[bus];
    }
    for (auto& [bus, sub] : parts) bus->Unsubscribe(sub);
  }
  // Called from one thread (the bus thread): the scratch vectors are reused, no allocation once
  // they have grown to the number of lanes.
  int Handle(int timeout_ms) override {
    std::vector<LcmBus*>& active = active_scratch_;
    active.clear();
    {
      // Only buses with a listener: asking the others for a descriptor would make LCM open
      // their receive side and take their traffic, which is what lanes avoid.
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& [bus, n] : listeners_) {
        if (n > 0) active.push_back(bus);
      }
    }
    if (active.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 10)));
      return 0;
    }
    std::vector<pollfd>& fds = fds_scratch_;
    fds.clear();
    for (LcmBus* bus : active) fds.push_back(pollfd{bus->Fileno(), POLLIN, 0});
    const int r = poll(fds.data(), fds.size(), timeout_ms);
    if (r < 0) return -1;
    int n = 0;
    for (size_t i = 0; i < fds.size(); ++i) {
      if ((fds[i].revents & POLLIN) == 0) continue;
      const int got = active[i]->Drain();
      if (got < 0) return n > 0 ? n : -1;
      n += got;
    }
    return n;
  }
  std::string url() const override { return url_; }

 private:
  std::string url_;
  std::unique_ptr<LcmBus> base_;
  std::vector<std::unique_ptr<LcmBus>> lanes_;
  std::map<std::string, LcmBus*> lane_of_;
  std::mutex mutex_;
  std::map<int, std::vector<std::pair<LcmBus*, int>>> subs_;
  std::map<LcmBus*, int> listeners_;
  int next_id_ = 1;
  std::vector<LcmBus*> active_scratch_;  // Handle() only
  std::vector<pollfd> fds_scratch_;      // Handle() only
};

}  // namespace

std::unique_ptr<Bus> MakeLcmBus(const std::string& url, bool self_test) {
  const ParsedUrl parsed = ParseUrl(url);
  std::unique_ptr<Bus> bus;
  if (parsed.lanes) {
    bus = std::make_unique<LanedBus>(url, parsed);
  } else {
    bus = std::make_unique<LcmBus>(parsed.lcm_url);
  }
  if (self_test && url.rfind("udpm://", 0) == 0) SelfTest(*bus);
  return bus;
}

}  // namespace tp
