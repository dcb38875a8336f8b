#pragma once
// The UDP unicast socket between two bridges (IPv4). Sends to the peer and receives from it on one
// socket, so the peer sees datagrams come from the port it sends to.
#include <cstdint>
#include <string>

#include "common/runtime/udp.hpp"

namespace tp::bridge {

class UdpLink {
 public:
  // Resolves the peer and binds listen_address:listen_port (port 0: any free port; address "":
  // the address of the interface the peer is routed through, never every interface). Throws
  // std::runtime_error naming the address and the fix when either fails.
  UdpLink(const std::string& listen_address, int listen_port, const std::string& peer_host,
          int peer_port);

  // Sends one datagram to the peer; false if the socket refused it.
  bool Send(const uint8_t* data, int size);
  static constexpr int kNothing = -1, kError = -2;
  // Receives one waiting datagram without blocking. Returns its full size (larger than `capacity`
  // when it was truncated), kNothing when none waits, kError on a socket error. *from_peer tells
  // whether it came from the peer's address and port.
  int Receive(uint8_t* buf, int capacity, bool* from_peer);
  int local_port() const { return socket_.port(); }
  const std::string& listen_address() const { return listen_address_; }

 private:
  static UdpOptions Options(const std::string& listen_address, int listen_port);

  UdpEndpoint peer_;
  std::string listen_address_;
  UdpSocket socket_;
};

}  // namespace tp::bridge
