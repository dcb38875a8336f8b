#pragma once
// The project's one UDP socket (IPv4): unicast or multicast, receive and send. Every process and
// tool that speaks UDP opens it here: the DTrack receiver and sender, the udpm bus's filtered
// receive socket, the bridges' link, the messaging benchmark and the tests' raw senders.
// Set-up errors throw std::runtime_error naming the address and the fix; SendTo, Receive and Wait
// never throw and never allocate.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace tp {

// An IPv4 address and port, in host byte order.
struct UdpEndpoint {
  uint32_t address = 0;
  uint16_t port = 0;
  bool operator==(const UdpEndpoint&) const = default;
  bool multicast() const { return (address >> 28) == 0xE; }
  std::string ToString() const;  // "192.168.1.2:7667"
};
std::string AddressText(uint32_t address);  // "192.168.1.2"

// Resolves `host` (an IPv4 address or a host name) and `port` (0..65535). Throws naming `what`
// (e.g. "peer", "multicast group") and the text that failed.
UdpEndpoint ResolveUdp(const std::string& host, int port, const std::string& what);
// The address of this host's interface the kernel routes `to` through ("192.168.1.2"). Throws
// when there is no route.
std::string RouteAddressTo(const UdpEndpoint& to);

struct UdpOptions {
  bool bind = true;                       // false: a socket that only sends
  std::string bind_address = "0.0.0.0";   // the local address ("0.0.0.0": every interface)
  int port = 0;                           // the local port (0: any free port)
  // Not empty: join this group on `multicast_interface` and bind to the group's address instead
  // of bind_address, so the socket takes only the group's traffic.
  std::string multicast_group;
  std::string multicast_interface = "0.0.0.0";
  bool reuse_port = false;     // share the port with other sockets (LCM's udpm processes)
  // IP_MULTICAST_ALL stays on only when asked: off, a socket receives the groups it joined, not
  // every group some socket on the host joined on its port.
  bool multicast_all = false;
  int multicast_ttl = 1;       // for datagrams sent to a group (0: they stay on this host)
  int receive_buffer = 1 << 20;  // [bytes], capped by the kernel at net.core.rmem_max
  int send_buffer = 0;           // [bytes], 0: the kernel's default
  int tos = 0;                   // IP_TOS (0: leave it), e.g. 0xb8 for DSCP EF
  std::string bind_hint;         // appended to a bind error: what to change
  // Runs on the new socket before it is bound (e.g. to attach a kernel filter, so nothing
  // unfiltered ever queues).
  std::function<void(int fd)> before_bind;
};

class UdpSocket {
 public:
  explicit UdpSocket(const UdpOptions& options);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Sends one datagram. Returns false if the kernel refused it (counted by the caller).
  bool SendTo(const UdpEndpoint& to, const void* data, size_t size);
  static constexpr long kNothing = -1, kError = -2;
  // Reads one pending datagram into buffer, without blocking. Returns its full length (0 for an
  // empty datagram; more than capacity when it was cut: only `capacity` bytes are in buffer),
  // kNothing when nothing is pending (or an earlier datagram was refused by a closed port),
  // kError on a socket error. *from (if given) is the sender.
  long Receive(void* buffer, size_t capacity, UdpEndpoint* from = nullptr);
  // Waits up to timeout_s for a datagram to become readable. Returns true if one is pending.
  bool Wait(double timeout_s);
  // Drops every datagram already queued.
  void Discard();
  int fd() const { return fd_; }
  int port() const { return port_; }  // the bound port (useful with port 0)

 private:
  void Configure(const UdpOptions& o);
  void Bind(const UdpOptions& o);

  int fd_ = -1;
  int port_ = 0;
};

}  // namespace tp
