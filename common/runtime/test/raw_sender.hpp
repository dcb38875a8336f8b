#pragma once
// Test helper: raw UDP datagrams to the LCM group's port on this host (ttl 0), each sender from a
// source port of its own, as a forged or foreign sender would write them.
#include <cstdint>
#include <vector>

#include "common/runtime/udp.hpp"

namespace tp::testutil {

class RawSender {
 public:
  explicit RawSender(int port, const char* group = "239.255.76.67")
      : socket_(SendOnly()), group_(ResolveUdp(group, port, "group")), loopback_{0x7f000001, group_.port} {}
  // To the group.
  void Send(const std::vector<uint8_t>& d) const { socket_.SendTo(group_, d.data(), d.size()); }
  // By unicast to 127.0.0.1 on the same port.
  void SendUnicast(const std::vector<uint8_t>& d) const { socket_.SendTo(loopback_, d.data(), d.size()); }

 private:
  static UdpOptions SendOnly() {
    UdpOptions o;
    o.bind = false;
    o.multicast_ttl = 0;
    return o;
  }
  mutable UdpSocket socket_;
  UdpEndpoint group_, loopback_;
};

}  // namespace tp::testutil
