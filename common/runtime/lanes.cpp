// Lanes: the `lanes=1` option of our LCM URLs, the lane scheme (one multicast port per high-rate
// channel) and the bus that reads a lane's socket itself. The channels come from the caller.
#include "common/runtime/lanes.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <regex>
#include <spdlog/spdlog.h>
#include <stdexcept>
#include <thread>

#include "common/runtime/clock.hpp"
#include "common/runtime/lcm_bus.hpp"
#include "common/runtime/lcm_datagram.hpp"

namespace tp {
namespace {

// One lane, received without LCM's receive thread. LCM's udpm provider reads every datagram on a
// thread of its own and hands it over through a pipe, so each message wakes two threads of the
// receiving process (its receive thread, then the one that dispatches). A lane is one multicast
// group and port that carries a single high-rate stream, so this part opens that socket itself
// and reads it on the thread that calls Drain() (a control loop's own): an
// input-clocked loop is woken once per message, a timer-clocked one not at all (it reads what
// queued in the kernel at the start of its cycle). The datagrams are LCM's own (the UDP multicast
// protocol of LCM: "LC02" short messages, "LC03" fragments of longer ones, reassembled here), so
// lcm-spy, lcm-logger and any LCM program on the lane's port still interoperate; publishing goes
// through LCM unchanged.
class UdpmLane final : public BusPart {
 public:
  UdpmLane(std::string url, std::string group, int port)
      : url_(std::move(url)), group_(std::move(group)), port_(port), lcm_(url_) {
    if (!lcm_.good()) throw std::runtime_error(LcmFixHint("cannot open LCM on " + url_));
    buffer_.resize(kMaxDatagram);
  }
  ~UdpmLane() override {
    if (fd_ >= 0) ::close(fd_);
  }
  bool Publish(const std::string& channel, const void* data, int size) override {
    return lcm_.publish(channel, data, static_cast<unsigned>(size)) == 0;
  }
  int Subscribe(const std::string& regex, RawHandler handler) override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    if (fd_ < 0) Open();
    Sub sub;
    sub.literal = IsLiteralChannel(regex);
    sub.name = regex;
    if (!sub.literal) sub.re = std::regex(regex, std::regex::extended);
    sub.handler = std::move(handler);
    if (subs_.empty()) DiscardQueued();  // what queued while nobody listened is stale
    const int id = next_id_++;
    subs_.emplace(id, std::move(sub));
    return id;
  }
  void Unsubscribe(int id) override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    subs_.erase(id);  // the socket stays open (a descriptor being polled is never closed)
  }
  // -1 until the first subscription (poll then just waits out its timeout).
  int Fileno() override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    return fd_;
  }
  // Reads at most kMaxDrain datagrams that are already waiting and dispatches every complete
  // message among them.
  int Drain() override {
    std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
    if (fd_ < 0) return 0;
    int messages = 0;
    for (int k = 0; k < kMaxDrain; ++k) {
      sockaddr_in from{};
      socklen_t from_len = sizeof(from);
      const ssize_t n = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT,
                                   reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK) break;
        if (errno == EINTR) continue;
        return messages > 0 ? messages : -1;
      }
      messages += Datagram(buffer_.data(), static_cast<size_t>(n), from, MonotonicSeconds());
    }
    return messages;
  }
  std::string url() const override { return url_; }

 private:
  static constexpr size_t kMaxDatagram = 65536;
  static constexpr int kMaxDrain = 64;

  struct Sub {
    bool literal = false;
    std::string name;
    std::regex re;
    RawHandler handler;
  };
  // Like LCM's udpm receive side: the port shared with every other process on this host
  // (SO_REUSEADDR/SO_REUSEPORT), joined to the group; but bound to the group's address, with
  // IP_MULTICAST_ALL off, so the socket takes only datagrams sent to the group it joined, never
  // one sent to this host's unicast address or to another group.
  void Open() {
    in_addr group{};
    if (inet_pton(AF_INET, group_.c_str(), &group) != 1) {
      throw std::invalid_argument("LCM URL " + url_ + ": '" + group_ + "' is not an IPv4 multicast address");
    }
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(LcmFixHint("cannot open a UDP socket for " + url_));
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &one, sizeof(one));
    // Room for a stall of the reading thread: about 0.5 s of a 1 kHz stream of 1 kB messages.
    // The kernel caps it at net.core.rmem_max.
    const int rcvbuf = 1 << 20;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr = group;
    addr.sin_port = htons(static_cast<uint16_t>(port_));
    const int zero = 0;
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof(zero));
    ip_mreq mreq{};
    mreq.imr_multiaddr = group;
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
        setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) {
      const std::string why = strerror(errno);
      ::close(fd);
      throw std::runtime_error(LcmFixHint("cannot listen on " + url_ + " (" + why + ")"));
    }
    fd_ = fd;
  }
  void DiscardQueued() {
    while (::recv(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT) >= 0) {
    }
    assembler_.Reset();
  }
  void Reject(const char* why) {
    if (rejected_++ == 0) {
      spdlog::warn("{}: ignored a datagram that is not an LCM message ({}); further ones are "
                   "ignored silently", url_, why);
    }
  }
  // One datagram; returns the number of messages it completed (0 or 1).
  int Datagram(const uint8_t* p, size_t n, const sockaddr_in& from, double t) {
    LcmDatagramAssembler::Message m;
    const char* why = nullptr;
    if (!assembler_.Take(p, n, from.sin_addr.s_addr, from.sin_port, &m, &why)) {
      if (why != nullptr) Reject(why);
      return 0;
    }
    Deliver(*m.channel, m.data, m.size, t);
    return 1;
  }
  void Deliver(const std::string& channel, const void* data, int size, double t) {
    for (auto& [id, sub] : subs_) {
      if (sub.literal ? sub.name == channel : std::regex_match(channel, sub.re)) sub.handler(channel, data, size, t);
    }
  }

  std::string url_, group_;
  int port_;
  lcm::LCM lcm_;  // publishing only: its receive side is never opened
  int fd_ = -1;
  std::recursive_mutex dispatch_mutex_;  // held while handlers run and while subs_ changes
  std::map<int, Sub> subs_;
  int next_id_ = 1;
  std::vector<uint8_t> buffer_;
  LcmDatagramAssembler assembler_;
  int64_t rejected_ = 0;  // datagrams that were not LCM messages (the first one is logged)
};

// The URL split into the part LCM reads and our own `lanes` option.
struct ParsedUrl {
  std::string lcm_url;  // without lanes=...
  bool lanes = false;
  std::string address;  // udpm only
  int port = 0;
  std::string options;  // the remaining "k=v&k=v"
};

ParsedUrl ParseUrl(const std::string& url, size_t lane_count) {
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
  const int top = port + 1000 * static_cast<int>(lane_count);
  if (port <= 0 || top > 65535) {
    throw std::invalid_argument(
        "LCM URL " + url + ": lanes=1 needs a udpm://ADDRESS:PORT URL whose lanes fit below port "
        "65535 (they take PORT+1000 ... PORT+" + std::to_string(1000 * lane_count) +
        "); use a udpm URL with a port below " +
        std::to_string(65535 - 1000 * static_cast<int>(lane_count)) + " or drop lanes=1");
  }
  p.address = base.substr(scheme.size(), colon - scheme.size());
  p.port = port;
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
      lanes_.push_back(std::make_unique<UdpmLane>(lane_url, parsed.address,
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
      std::regex re;
      try {
        re = std::regex(regex, std::regex::extended);
      } catch (const std::regex_error& e) {
        throw std::invalid_argument("channel pattern '" + regex + "' on " + url_ +
                                    " is not a POSIX extended regular expression (" + e.what() +
                                    "); fix the pattern (e.g. 'HAPTIC_.*')");
      }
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
  std::vector<std::unique_ptr<UdpmLane>> lanes_;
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
  } else {
    bus = std::make_unique<LcmBus>(parsed.lcm_url);
  }
  if (self_test && url.rfind("udpm://", 0) == 0) LcmSelfTest(*bus);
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
