#include "common/runtime/udp.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <stdexcept>

namespace tp {
namespace {

sockaddr_in ToSockaddr(const UdpEndpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(e.address);
  a.sin_port = htons(e.port);
  return a;
}

UdpEndpoint FromSockaddr(const sockaddr_in& a) { return {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)}; }

void SetInt(int fd, int level, int name, int value) { setsockopt(fd, level, name, &value, sizeof(value)); }

}  // namespace

std::string AddressText(uint32_t address) {
  const in_addr a{htonl(address)};
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a, text, sizeof(text));
  return text;
}

std::string UdpEndpoint::ToString() const { return AddressText(address) + ":" + std::to_string(port); }

UdpEndpoint ResolveUdp(const std::string& host, int port, const std::string& what) {
  if (port < 0 || port > 65535) {
    throw std::runtime_error(what + " port " + std::to_string(port) + " is outside 0..65535");
  }
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res);
    if (rc != 0 || res == nullptr) {
      throw std::runtime_error(what + " '" + host + "' is not an IPv4 address or a known host name (" +
                               gai_strerror(rc) + ")");
    }
    a = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
    freeaddrinfo(res);
  }
  return {ntohl(a.s_addr), static_cast<uint16_t>(port)};
}

// A connected UDP socket sends nothing: connecting it only picks the route.
std::string RouteAddressTo(const UdpEndpoint& to) {
  const sockaddr_in peer = ToSockaddr(to);
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in local{};
  socklen_t len = sizeof(local);
  const bool ok = fd >= 0 && connect(fd, reinterpret_cast<const sockaddr*>(&peer), sizeof(peer)) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0;
  const std::string err = strerror(errno);
  if (fd >= 0) close(fd);
  if (!ok) throw std::runtime_error("no route to " + to.ToString() + " (" + err + ")");
  return AddressText(ntohl(local.sin_addr.s_addr));
}

UdpSocket::UdpSocket(const UdpOptions& options) {
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot create a UDP socket: ") + strerror(errno));
  try {
    Configure(options);
    if (options.bind) Bind(options);
  } catch (...) {
    close(fd_);
    throw;
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) close(fd_);
}

void UdpSocket::Configure(const UdpOptions& o) {
  if (o.reuse_port) {
    SetInt(fd_, SOL_SOCKET, SO_REUSEADDR, 1);
    SetInt(fd_, SOL_SOCKET, SO_REUSEPORT, 1);
  }
  if (o.receive_buffer > 0) SetInt(fd_, SOL_SOCKET, SO_RCVBUF, o.receive_buffer);
  if (o.send_buffer > 0) SetInt(fd_, SOL_SOCKET, SO_SNDBUF, o.send_buffer);
  if (o.tos != 0) SetInt(fd_, IPPROTO_IP, IP_TOS, o.tos);
  SetInt(fd_, IPPROTO_IP, IP_MULTICAST_ALL, o.multicast_all ? 1 : 0);
  const unsigned char ttl = static_cast<unsigned char>(o.multicast_ttl), loop = 1;
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl));
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop));
  if (o.before_bind) o.before_bind(fd_);
}

void UdpSocket::Bind(const UdpOptions& o) {
  const bool group = !o.multicast_group.empty();
  const std::string& where = group ? o.multicast_group : o.bind_address;
  const UdpEndpoint local = ResolveUdp(where, o.port, group ? "multicast group" : "bind address");
  if (group && !local.multicast()) {
    throw std::runtime_error("multicast group '" + where + "' is not a multicast address (224.0.0.0/4)");
  }
  const sockaddr_in addr = ToSockaddr(local);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    throw std::runtime_error("cannot bind UDP " + local.ToString() + " (" + strerror(errno) + ")" +
                             (o.bind_hint.empty() ? "" : "; " + o.bind_hint));
  }
  if (group) {
    ip_mreq mreq{};
    mreq.imr_multiaddr = addr.sin_addr;
    mreq.imr_interface.s_addr = htonl(ResolveUdp(o.multicast_interface, 0, "multicast interface").address);
    if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) {
      throw std::runtime_error("cannot join multicast group " + where + " (" + strerror(errno) +
                               "); check that the interface has multicast (e.g. `ip route add "
                               "224.0.0.0/4 dev lo`)");
    }
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.sin_port);
}

bool UdpSocket::SendTo(const UdpEndpoint& to, const void* data, size_t size) {
  const sockaddr_in addr = ToSockaddr(to);
  const ssize_t n = sendto(fd_, data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  return n == static_cast<ssize_t>(size);
}

long UdpSocket::Receive(void* buffer, size_t capacity, UdpEndpoint* from) {
  sockaddr_in addr{};
  socklen_t len = sizeof(addr);
  for (;;) {
    const ssize_t n = recvfrom(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT,
                               reinterpret_cast<sockaddr*>(&addr), &len);
    if (n >= 0) {
      if (from != nullptr) *from = FromSockaddr(addr);
      return static_cast<long>(n);
    }
    if (errno == EINTR) continue;
    return (errno == EAGAIN || errno == EWOULDBLOCK || errno == ECONNREFUSED) ? kNothing : kError;
  }
}

bool UdpSocket::Wait(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
  return poll(&p, 1, ms) > 0 && (p.revents & POLLIN);
}

void UdpSocket::Discard() {
  char byte;
  while (recv(fd_, &byte, 1, MSG_DONTWAIT | MSG_TRUNC) >= 0) {
  }
}

}  // namespace tp
