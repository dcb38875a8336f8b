#pragma once
// An LCM udpm bus that receives on a socket of its own, through a kernel channel filter: the
// default for udpm URLs (see lanes.hpp, MakeLcmBus) and what each lane is made of.
//
// Every channel stays on the URL's one port, so upstream lcm-spy, lcm-logger and lcm-logplayer on
// the same URL see and replay everything. What LCM's udpm provider would cost a process on a
// shared port is avoided two ways:
//  - the socket carries a BPF filter (channel_filter.hpp) that admits only the channels the
//    process subscribed to by name, rebuilt on every Subscribe/Unsubscribe; the kernel drops
//    every other datagram in its receive path, so other processes' traffic never wakes a thread
//    here (a subscription to a pattern, as tp-spy's or tp-log's ".*", admits everything);
//  - the socket is read on the thread that calls Handle()/Drain() (a control loop's own or the
//    bus thread), not by LCM's receive thread that hands each message over through a pipe, so
//    a message wakes one thread, not two.
// The socket is bound to the group's address with IP_MULTICAST_ALL off (docs/security.md): it
// takes only datagrams sent to the group it joined, never one sent to this host's unicast address
// or to another group. The datagrams are LCM's own (lcm_datagram.hpp: short ones and fragments of
// long ones, reassembled per sender); publishing goes through LCM unchanged.
#include <cstdint>
#include <map>
#include <optional>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/runtime/lcm_bus.hpp"
#include "common/runtime/lcm_datagram.hpp"
#include "common/runtime/udp.hpp"

namespace tp {

class UdpmBus final : public BusPart {
 public:
  // Publishes through LCM on `lcm_url` (a plain udpm URL) and receives the datagrams sent to
  // `group`:`port`; url() is `url` (the caller's URL, options and all). Throws std::invalid_argument
  // naming the URL when `group` is no IPv4 address, std::runtime_error with LcmFixHint() when the
  // socket cannot listen or LCM cannot open the URL.
  UdpmBus(std::string url, const std::string& lcm_url, const std::string& group, int port);
  ~UdpmBus() override;
  bool Publish(const std::string& channel, const void* data, int size) override;
  // A channel name updates the filter to admit it; a pattern (compiled as POSIX extended; throws
  // std::invalid_argument naming it when malformed) makes the socket admit everything.
  int Subscribe(const std::string& regex, RawHandler handler) override;
  // Waits for a dispatch in progress; the filter then no longer admits the channel (unless
  // another subscription names it).
  void Unsubscribe(int id) override;
  int Fileno() override;
  // Reads at most kMaxDrain datagrams that are already waiting and dispatches every complete
  // message among them to its subscribers. Returns the messages dispatched, -1 on an error.
  static constexpr int kMaxDrain = 64;
  int Drain() override;
  std::string url() const override { return url_; }
  // Datagrams the socket took (what the filter admitted), since the start; for tests.
  int64_t datagrams_read() const;

 private:
  struct Sub {
    bool literal = false;
    std::string name;
    std::regex re;
    RawHandler handler;
  };
  static constexpr size_t kMaxDatagram = 65536;
  // Senders whose long messages are in reassembly at a time (LCM sends a message's fragments in
  // a row, so one message per sender).
  static constexpr size_t kMaxSenders = 16;

  void Open(const std::string& group);
  void UpdateFilter(int fd);  // on the socket being opened, then on socket_
  void DiscardQueued();
  int Datagram(const uint8_t* p, size_t n, uint32_t from_addr, uint16_t from_port, double t);
  int Deliver(const std::string& channel, const void* data, int size, double t);
  void Reject(const char* why);

  std::string url_;
  int port_;
  lcm::LCM lcm_;  // publishing only: its receive side is never opened
  std::optional<UdpSocket> socket_;
  mutable std::recursive_mutex dispatch_mutex_;  // held while handlers run and while subs_ changes
  std::map<int, Sub> subs_;
  int next_id_ = 1;
  std::vector<uint8_t> buffer_;
  LcmDatagramAssembler short_;                            // LC02: no state between datagrams
  std::map<uint64_t, LcmDatagramAssembler> fragments_;    // LC03, by sender (address, port)
  int64_t rejected_ = 0;  // datagrams that were not LCM messages (the first one is logged)
  int64_t read_ = 0;
  bool filter_warned_ = false;
};

}  // namespace tp
