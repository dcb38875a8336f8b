#include "tools/bridge/udp_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace tp::bridge {

UdpLink::UdpLink(const std::string& listen_address, int listen_port, const std::string& peer_host,
                 int peer_port) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(peer_host.c_str(), std::to_string(peer_port).c_str(), &hints, &res);
  if (rc != 0 || res == nullptr) {
    throw std::runtime_error("tp-bridge: cannot resolve peer '" + peer_host + "': " +
                             gai_strerror(rc) + " (use an IPv4 address or a resolvable host name)");
  }
  std::memcpy(&peer_, res->ai_addr, sizeof(peer_));
  freeaddrinfo(res);

  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("tp-bridge: socket(): ") + strerror(errno));
  // Bigger buffers ride out bursts; the kernel caps them at net.core.{r,w}mem_max.
  const int buf = 4 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buf, sizeof(buf));
  setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &buf, sizeof(buf));
  // A unicast socket must not receive LCM multicast traffic that happens to use the same port.
  const int zero = 0;
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof(zero));
  // DSCP EF (expedited forwarding): networks that honour it queue haptic traffic first.
  const int tos = 0xb8;
  setsockopt(fd_, IPPROTO_IP, IP_TOS, &tos, sizeof(tos));

  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<uint16_t>(listen_port));
  if (inet_pton(AF_INET, listen_address.c_str(), &local.sin_addr) != 1) {
    close(fd_);
    throw std::runtime_error("tp-bridge: listen address '" + listen_address +
                             "' is not an IPv4 address (use 0.0.0.0 for all interfaces)");
  }
  if (bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string err = strerror(errno);
    close(fd_);
    throw std::runtime_error("tp-bridge: cannot bind UDP " + listen_address + ":" +
                             std::to_string(listen_port) + ": " + err +
                             " (another bridge on this port? choose another `listen` port)");
  }
  socklen_t len = sizeof(local);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
  local_port_ = ntohs(local.sin_port);
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) close(fd_);
}

bool UdpLink::Send(const uint8_t* data, int size) {
  const ssize_t n = sendto(fd_, data, static_cast<size_t>(size), 0,
                           reinterpret_cast<const sockaddr*>(&peer_), sizeof(peer_));
  return n == size;
}

int UdpLink::Receive(uint8_t* buf, int capacity, bool* from_peer) {
  sockaddr_in from{};
  socklen_t len = sizeof(from);
  const ssize_t n = recvfrom(fd_, buf, static_cast<size_t>(capacity), MSG_TRUNC,
                             reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    // ECONNREFUSED: an earlier datagram hit a closed port (the peer is not running yet).
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED || errno == EINTR) {
      return kNothing;
    }
    return kError;
  }
  *from_peer = from.sin_addr.s_addr == peer_.sin_addr.s_addr && from.sin_port == peer_.sin_port;
  return static_cast<int>(n);
}

}  // namespace tp::bridge
