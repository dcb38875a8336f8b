// Our options of LCM URLs (`lanes`, `filter`), the bus each URL opens, and the lane scheme (one
// multicast port per high-rate channel). The channels come from the caller.
#include "common/runtime/lanes.hpp"

#include <errno.h>
#include <poll.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <thread>

#include "common/runtime/lcm_bus.hpp"
#include "common/runtime/udpm_bus.hpp"

namespace tp {
namespace {

// The URL split into the part LCM reads and our own options.
struct ParsedUrl {
  std::string lcm_url;  // without our options
  bool lanes = false;   // lanes=1
  bool filter = true;   // filter=0 turns the filtered receive of a udpm URL off
  bool udpm = false;
  std::string address;  // udpm only
  int port = 0;         // udpm only (-1: not a number)
  std::string options;  // the remaining "k=v&k=v"
};

// The value of our boolean option `key`=`value` of `url`; throws std::invalid_argument naming both.
bool BoolOption(const std::string& url, const std::string& key, const std::string& value) {
  if (value == "1" || value == "true") return true;
  if (value == "0" || value == "false") return false;
  throw std::invalid_argument("LCM URL " + url + ": " + key + "=" + value + " is not a boolean; write " +
                              key + "=1 or " + key + "=0");
}

// Address and port of a udpm URL's `base` (the part before '?'), with LCM's defaults for what it
// leaves out (239.255.76.67, 7667); port -1 when it is not a number.
void SplitUdpm(const std::string& base, ParsedUrl& p) {
  const std::string scheme = "udpm://";
  p.udpm = base.rfind(scheme, 0) == 0;
  if (!p.udpm) return;
  const std::string network = base.substr(scheme.size());
  const auto colon = network.rfind(':');
  p.address = network.substr(0, colon);
  if (p.address.empty()) p.address = "239.255.76.67";
  p.port = 7667;
  if (colon == std::string::npos) return;
  try {
    size_t used = 0;
    p.port = std::stoi(network.substr(colon + 1), &used);
    if (used != network.size() - colon - 1) p.port = -1;
  } catch (const std::exception&) {
    p.port = -1;
  }
}

ParsedUrl ParseUrl(const std::string& url, size_t lane_count) {
  ParsedUrl p;
  const auto q = url.find('?');
  const std::string base = url.substr(0, q);
  std::string kept;
  if (q != std::string::npos) {
    const std::string rest = url.substr(q + 1);
    size_t start = 0;
    while (start <= rest.size()) {
      const size_t amp = std::min(rest.find('&', start), rest.size());
      const std::string opt = rest.substr(start, amp - start);
      if (opt.rfind("lanes=", 0) == 0) {
        p.lanes = BoolOption(url, "lanes", opt.substr(6));
      } else if (opt.rfind("filter=", 0) == 0) {
        p.filter = BoolOption(url, "filter", opt.substr(7));
      } else if (!opt.empty()) {
        kept += (kept.empty() ? "" : "&") + opt;
      }
      start = amp + 1;
    }
  }
  p.options = kept;
  p.lcm_url = base + (kept.empty() ? "" : "?" + kept);
  SplitUdpm(base, p);
  if (p.udpm && (p.port <= 0 || p.port > 65535)) {
    throw std::invalid_argument("LCM URL " + url + ": the port is not a number from 1 to 65535; write "
                                "udpm://ADDRESS:PORT (e.g. udpm://239.255.76.67:7667?ttl=0)");
  }
  const int top = p.port + 1000 * static_cast<int>(lane_count);
  if (p.lanes && (!p.udpm || top > 65535)) {
    throw std::invalid_argument(
        "LCM URL " + url + ": lanes=1 needs a udpm://ADDRESS:PORT URL whose lanes fit below port "
        "65535 (they take PORT+1000 ... PORT+" + std::to_string(1000 * lane_count) +
        "); use a udpm URL with a port below " +
        std::to_string(65535 - 1000 * static_cast<int>(lane_count)) + " or drop lanes=1");
  }
  return p;
}

// The plain LCM URL of lane i.
std::string LaneUrl(const ParsedUrl& parsed, size_t i) {
  return "udpm://" + parsed.address + ":" +
         std::to_string(parsed.port + 1000 * static_cast<int>(i + 1)) +
         (parsed.options.empty() ? "" : "?" + parsed.options);
}

// Lanes: each high-rate point-to-point stream on a multicast port of its own, so the kernel hands
// a packet only to the processes that subscribed to it (on one shared port every process wakes
// for every packet of the stack and throws most away). Channel i of the lane list travels on
// PORT + 1000 * (i + 1); everything else on PORT. A subscription by a literal name listens on that
// channel's port alone; a pattern listens on PORT and on the lane of every lane channel it
// matches (tp-spy's ".*" hears everything).
class LanedBus final : public Bus {
 public:
  LanedBus(std::string url, const ParsedUrl& parsed, std::vector<std::string> lane_channels)
      : url_(std::move(url)), lane_channels_(std::move(lane_channels)) {
    base_ = std::make_unique<LcmBus>(parsed.lcm_url);
    for (size_t i = 0; i < lane_channels_.size(); ++i) {
      const std::string lane_url = LaneUrl(parsed, i);
      lanes_.push_back(std::make_unique<UdpmBus>(lane_url, lane_url, parsed.address,
                                                 parsed.port + 1000 * static_cast<int>(i + 1)));
      lane_of_[lane_channels_[i]] = lanes_.back().get();
    }
  }
  ~LanedBus() override {
    // Unsubscribe before the buses go (each waits for its running handler).
    std::map<int, std::vector<std::pair<BusPart*, int>>> subs;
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
    std::vector<BusPart*> targets;
    if (IsLiteralChannel(regex)) {
      auto it = lane_of_.find(regex);
      targets.push_back(it == lane_of_.end() ? base_.get() : it->second);
    } else {
      targets.push_back(base_.get());
      const std::regex re = CompileChannelPattern(regex, url_);
      for (size_t i = 0; i < lane_channels_.size(); ++i) {
        if (std::regex_match(lane_channels_[i], re)) targets.push_back(lanes_[i].get());
      }
    }
    auto shared = std::make_shared<RawHandler>(std::move(handler));
    std::vector<std::pair<BusPart*, int>> parts;
    for (BusPart* bus : targets) {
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
    std::vector<std::pair<BusPart*, int>> parts;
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
    std::vector<BusPart*>& active = active_scratch_;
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
    for (BusPart* bus : active) fds.push_back(pollfd{bus->Fileno(), POLLIN, 0});
    const int r = poll(fds.data(), fds.size(), timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -1;  // a signal (e.g. the stop request) is no error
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
  std::vector<std::string> lane_channels_;  // in port order
  std::unique_ptr<LcmBus> base_;
  std::vector<std::unique_ptr<UdpmBus>> lanes_;
  std::map<std::string, BusPart*> lane_of_;
  std::mutex mutex_;
  std::map<int, std::vector<std::pair<BusPart*, int>>> subs_;
  std::map<BusPart*, int> listeners_;
  int next_id_ = 1;
  std::vector<BusPart*> active_scratch_;  // Handle() only
  std::vector<pollfd> fds_scratch_;      // Handle() only
};

}  // namespace

std::unique_ptr<Bus> MakeLcmBus(const std::string& url, const std::vector<std::string>& lane_channels,
                                bool self_test) {
  const ParsedUrl parsed = ParseUrl(url, lane_channels.size());
  std::unique_ptr<Bus> bus;
  if (parsed.lanes) {
    bus = std::make_unique<LanedBus>(url, parsed, lane_channels);
  } else if (parsed.udpm && parsed.filter) {
    bus = std::make_unique<UdpmBus>(url, parsed.lcm_url, parsed.address, parsed.port);
  } else {
    bus = std::make_unique<LcmBus>(parsed.lcm_url);  // filter=0, or not udpm (memq://, file://)
  }
  if (self_test && parsed.udpm) LcmSelfTest(*bus);
  return bus;
}

std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url,
                                                          const std::vector<std::string>& lane_channels) {
  const ParsedUrl parsed = ParseUrl(url, lane_channels.size());
  std::vector<std::pair<std::string, std::string>> out;
  if (!parsed.lanes) return out;
  for (size_t i = 0; i < lane_channels.size(); ++i)
    out.emplace_back(lane_channels[i], LaneUrl(parsed, i));
  return out;
}

}  // namespace tp
