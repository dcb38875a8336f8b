// The udpm bus with its own, filtered receive socket.
#include "common/runtime/udpm_bus.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cstring>
#include <spdlog/spdlog.h>
#include <stdexcept>

#include "common/runtime/channel_filter.hpp"
#include "common/runtime/clock.hpp"

namespace tp {
namespace {

constexpr uint32_t kMagicLong = 0x4c433033;  // "LC03"

bool IsFragment(const uint8_t* p, size_t n) {
  return n >= 4 && ((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3]) == kMagicLong;
}

}  // namespace

UdpmBus::UdpmBus(std::string url, const std::string& lcm_url, const std::string& group, int port)
    : url_(std::move(url)), port_(port), lcm_(lcm_url) {
  if (!lcm_.good()) throw std::runtime_error(LcmFixHint("cannot open LCM on " + url_));
  buffer_.resize(kMaxDatagram);
  Open(group);
}

UdpmBus::~UdpmBus() = default;

bool UdpmBus::Publish(const std::string& channel, const void* data, int size) {
  return lcm_.publish(channel, data, static_cast<unsigned>(size)) == 0;
}

int UdpmBus::Subscribe(const std::string& regex, RawHandler handler) {
  Sub sub;
  sub.literal = IsLiteralChannel(regex);
  sub.name = regex;
  if (!sub.literal) sub.re = CompileChannelPattern(regex, url_);
  sub.handler = std::move(handler);
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  if (subs_.empty()) DiscardQueued();  // what queued while nobody listened is stale
  const int id = next_id_++;
  subs_.emplace(id, std::move(sub));
  UpdateFilter(socket_->fd());
  return id;
}

void UdpmBus::Unsubscribe(int id) {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  if (subs_.erase(id) > 0) UpdateFilter(socket_->fd());  // the socket stays open (it may be being polled)
}

int UdpmBus::Fileno() { return socket_->fd(); }

int UdpmBus::Drain() {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  int messages = 0;
  for (int k = 0; k < kMaxDrain; ++k) {
    UdpEndpoint from;
    const long n = socket_->Receive(buffer_.data(), buffer_.size(), &from);
    if (n == UdpSocket::kNothing) break;
    if (n == UdpSocket::kError) return messages > 0 ? messages : -1;
    ++read_;
    const size_t size = std::min(static_cast<size_t>(n), buffer_.size());
    messages += Datagram(buffer_.data(), size, from.address, from.port, MonotonicSeconds());
  }
  return messages;
}

int64_t UdpmBus::datagrams_read() const {
  std::lock_guard<std::recursive_mutex> dispatch(dispatch_mutex_);
  return read_;
}

// Like LCM's udpm receive side: the port shared with every other process on this host
// (SO_REUSEADDR/SO_REUSEPORT), joined to the group; but bound to the group's address, with
// IP_MULTICAST_ALL off, so the socket takes only datagrams sent to the group it joined. The
// filter (admitting nothing yet) is attached before the bind, so nothing unfiltered ever queues.
void UdpmBus::Open(const std::string& group_text) {
  in_addr group{};
  if (inet_pton(AF_INET, group_text.c_str(), &group) != 1) {
    throw std::invalid_argument("LCM URL " + url_ + ": '" + group_text + "' is not an IPv4 multicast address");
  }
  UdpOptions o;
  o.port = port_;
  o.multicast_group = group_text;
  o.reuse_port = true;
  // Room for a stall of the reading thread: about 0.5 s of a 1 kHz stream of 1 kB messages (or
  // 80 ms of the whole loopback stack for a reader of everything).
  o.receive_buffer = 1 << 20;
  o.before_bind = [this](int fd) { UpdateFilter(fd); };
  try {
    socket_.emplace(o);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(LcmFixHint("cannot listen on " + url_ + " (" + e.what() + ")"));
  }
}

// The filter for the subscriptions now: the names of the literal ones, or everything when one is
// a pattern. Should the kernel refuse the program (or it be too long), the socket goes without a
// filter: every datagram is then read and matched here, slower but never missing a message.
void UdpmBus::UpdateFilter(int fd) {
  std::vector<std::string> names;
  bool all = false;
  for (const auto& [id, sub] : subs_) {
    if (sub.literal) {
      names.push_back(sub.name);
    } else {
      all = true;
    }
  }
  bool ok = false;
  try {
    ok = AttachFilter(fd, all ? AcceptAllProgram() : ChannelFilterProgram(names));
  } catch (const std::length_error& e) {
    spdlog::warn("{}: {}; receiving every channel instead", url_, e.what());
  }
  if (ok) return;
  if (!filter_warned_) {
    filter_warned_ = true;
    spdlog::warn("{}: the kernel refused the channel filter ({}); every datagram on the port is "
                 "read and matched in the process", url_, strerror(errno));
  }
  setsockopt(fd, SOL_SOCKET, SO_DETACH_FILTER, nullptr, 0);
}

void UdpmBus::DiscardQueued() {
  socket_->Discard();
  fragments_.clear();
}

void UdpmBus::Reject(const char* why) {
  if (rejected_++ == 0) {
    spdlog::warn("{}: ignored a datagram that is not an LCM message ({}); further ones are "
                 "ignored silently", url_, why);
  }
}

// One datagram; returns the number of messages it completed and delivered (0 or 1). A fragment
// goes to its sender's reassembly (at most kMaxSenders at a time: a new sender beyond that
// abandons the message of another).
int UdpmBus::Datagram(const uint8_t* p, size_t n, uint32_t from_addr, uint16_t from_port, double t) {
  LcmDatagramAssembler* assembler = &short_;
  if (IsFragment(p, n)) {
    const uint64_t sender = (uint64_t{from_addr} << 16) | from_port;
    if (fragments_.size() >= kMaxSenders && fragments_.count(sender) == 0) fragments_.erase(fragments_.begin());
    assembler = &fragments_[sender];
  }
  LcmDatagramAssembler::Message m;
  const char* why = nullptr;
  if (!assembler->Take(p, n, from_addr, from_port, &m, &why)) {
    if (why != nullptr) Reject(why);
    return 0;
  }
  return Deliver(*m.channel, m.data, m.size, t);
}

int UdpmBus::Deliver(const std::string& channel, const void* data, int size, double t) {
  int delivered = 0;
  for (auto& [id, sub] : subs_) {
    if (sub.literal ? sub.name == channel : std::regex_match(channel, sub.re)) {
      sub.handler(channel, data, size, t);
      delivered = 1;
    }
  }
  return delivered;
}

}  // namespace tp
