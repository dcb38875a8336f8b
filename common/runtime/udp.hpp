#pragma once
// Minimal UDP sockets (the DTrack datagrams): a non-blocking receiver (unicast or multicast) and a
// sender. Set-up errors throw std::runtime_error naming the address and the fix; Receive/Send never
// throw and never allocate.
#include <cstddef>
#include <cstdint>
#include <string>

namespace tp {

class UdpReceiver {
 public:
  // Binds to `bind_address`:`port` (bind_address "0.0.0.0" for any). If `multicast_group` is not
  // empty, joins it on `multicast_interface` (an interface address, "0.0.0.0" for the default).
  UdpReceiver(const std::string& bind_address, int port, const std::string& multicast_group = "",
              const std::string& multicast_interface = "0.0.0.0");
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  // Reads one pending datagram into buffer. Returns its full length (which may exceed capacity:
  // the datagram was cut, only `capacity` bytes are in buffer), 0 when nothing is pending, -1 on a
  // socket error.
  long Receive(char* buffer, size_t capacity);
  // Waits up to timeout_s for a datagram to become readable. Returns true if one is pending.
  bool Wait(double timeout_s);
  int port() const { return port_; }  // the bound port (useful with port 0)

 private:
  int fd_ = -1;
  int port_ = 0;
};

class UdpSender {
 public:
  // Resolves `host` (IPv4 address or name, unicast or multicast) and `port`. Multicast datagrams
  // stay on this host when ttl = 0.
  UdpSender(const std::string& host, int port, int multicast_ttl = 1);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  // Sends one datagram. Returns false if the kernel refused it (counted by the caller).
  bool Send(const char* data, size_t size);

 private:
  int fd_ = -1;
  unsigned char addr_[16] = {};  // sockaddr_in
};

}  // namespace tp
