#pragma once
// Test helper: raw UDP datagrams to the LCM group's port on this host (ttl 0), each sender from a
// source port of its own, as a forged or foreign sender would write them.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace tp::testutil {

class RawSender {
 public:
  explicit RawSender(int port, const char* group = "239.255.76.67") : fd_(socket(AF_INET, SOCK_DGRAM, 0)) {
    const unsigned char ttl = 0, loop = 1;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl));
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop));
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, group, &to_.sin_addr);
  }
  ~RawSender() { close(fd_); }
  RawSender(const RawSender&) = delete;
  RawSender& operator=(const RawSender&) = delete;
  // To the group.
  void Send(const std::vector<uint8_t>& d) const {
    sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof(to_));
  }
  // By unicast to 127.0.0.1 on the same port.
  void SendUnicast(const std::vector<uint8_t>& d) const {
    sockaddr_in to = to_;
    inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

}  // namespace tp::testutil
