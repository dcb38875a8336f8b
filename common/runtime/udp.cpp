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
#include <cstring>
#include <stdexcept>

namespace tp {
namespace {

in_addr ParseAddress(const std::string& text, const std::string& what) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(text.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
    throw std::runtime_error(what + " '" + text + "' is not an IPv4 address or a known host name");
  }
  a = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return a;
}

void CheckPort(int port, bool allow_zero) {
  if (port < (allow_zero ? 0 : 1) || port > 65535) {
    throw std::runtime_error("UDP port " + std::to_string(port) + " is outside 1..65535");
  }
}

}  // namespace

UdpReceiver::UdpReceiver(const std::string& bind_address, int port,
                         const std::string& multicast_group, const std::string& multicast_interface) {
  CheckPort(port, true);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot create a UDP socket: ") + strerror(errno));
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  const int rcvbuf = 1 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  // A multicast receiver binds to the group (or any) so it only sees the group's traffic.
  addr.sin_addr = ParseAddress(multicast_group.empty() ? bind_address : multicast_group,
                               multicast_group.empty() ? "bind address" : "multicast group");
  if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string err = strerror(errno);
    close(fd_);
    throw std::runtime_error("cannot bind UDP " + (multicast_group.empty() ? bind_address : multicast_group) +
                             ":" + std::to_string(port) + " (" + err +
                             "); is another tp-tracking running? choose another udp.port");
  }
  if (!multicast_group.empty()) {
    ip_mreq mreq{};
    mreq.imr_multiaddr = addr.sin_addr;
    mreq.imr_interface = ParseAddress(multicast_interface, "multicast interface");
    if (!IN_MULTICAST(ntohl(mreq.imr_multiaddr.s_addr)) ||
        setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0) {
      const std::string err = IN_MULTICAST(ntohl(mreq.imr_multiaddr.s_addr)) ? strerror(errno)
                                                                            : "not a multicast address";
      close(fd_);
      throw std::runtime_error("cannot join multicast group " + multicast_group + " (" + err +
                               "); check udp.multicast_group and that the interface has multicast "
                               "(e.g. `ip route add 224.0.0.0/4 dev lo`)");
    }
  }
  socklen_t len = sizeof(addr);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

UdpReceiver::~UdpReceiver() {
  if (fd_ >= 0) close(fd_);
}

long UdpReceiver::Receive(char* buffer, size_t capacity) {
  const ssize_t n = recv(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? 0 : -1;
  return static_cast<long>(n);
}

bool UdpReceiver::Wait(double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
  return poll(&p, 1, ms) > 0 && (p.revents & POLLIN);
}

UdpSender::UdpSender(const std::string& host, int port, int multicast_ttl) {
  CheckPort(port, false);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot create a UDP socket: ") + strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr = ParseAddress(host, "destination");
  if (IN_MULTICAST(ntohl(addr.sin_addr.s_addr))) {
    const unsigned char ttl = static_cast<unsigned char>(multicast_ttl);
    const unsigned char loop = 1;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl));
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop));
  }
  static_assert(sizeof(addr_) >= sizeof(sockaddr_in));
  std::memcpy(addr_, &addr, sizeof(addr));
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) close(fd_);
}

bool UdpSender::Send(const char* data, size_t size) {
  const ssize_t n = sendto(fd_, data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(addr_),
                           sizeof(sockaddr_in));
  return n == static_cast<ssize_t>(size);
}

}  // namespace tp
