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
namespace {

// The address of the interface the kernel routes `peer` through (a connected UDP socket sends
// nothing, it only picks the route).
std::string RouteAddressTo(const sockaddr_in& peer) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in local{};
  socklen_t len = sizeof(local);
  const bool ok = fd >= 0 && connect(fd, reinterpret_cast<const sockaddr*>(&peer), sizeof(peer)) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0;
  const std::string err = strerror(errno);
  if (fd >= 0) close(fd);
  char text[INET_ADDRSTRLEN] = {};
  if (!ok || inet_ntop(AF_INET, &local.sin_addr, text, sizeof(text)) == nullptr) {
    throw std::runtime_error("tp-bridge: no route to the peer to choose a listen address from (" + err +
                             "): set `listen: ADDRESS:PORT`");
  }
  return text;
}

}  // namespace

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
  try {
    listen_address_ = listen_address.empty() ? RouteAddressTo(peer_) : listen_address;
  } catch (...) {
    close(fd_);
    throw;
  }
  if (inet_pton(AF_INET, listen_address_.c_str(), &local.sin_addr) != 1) {
    close(fd_);
    throw std::runtime_error("tp-bridge: listen address '" + listen_address_ +
                             "' is not an IPv4 address (leave it out to bind the interface towards "
                             "the peer; 0.0.0.0 binds every interface)");
  }
  if (bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string err = strerror(errno);
    close(fd_);
    throw std::runtime_error("tp-bridge: cannot bind UDP " + listen_address_ + ":" +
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
