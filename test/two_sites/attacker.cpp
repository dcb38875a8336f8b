// two_sites_attacker: what an attacker on the network sends at the robot's host, for the security
// tests (test/two_sites, the namespace <prefix>_attack).
//
//   two_sites_attacker capture --port P --out FILE
//       (on the robot's host, as a tap on its link) records every UDP datagram that arrives for
//       port P (the bridge's) until SIGTERM: the genuine traffic an attacker would replay.
//   two_sites_attacker attack --capture FILE --target ROBOT --spoof OPERATOR --bridge-port P
//       --lcm-host ROBOT_SIDE --lcm-port L --lanes N --robot-key HEX
//       sends, with the operator's address forged as the source (raw socket) to ROBOT:P: every
//       captured datagram again (replays), each with one bit flipped, HELLOs and DATA from a key pair
//       of its own, and plain (unauthenticated) bridge datagrams carrying a hand target and an
//       e-stop release; and from its own address, LCM datagrams with a hand target and an e-stop
//       release by unicast to LCM's port L and to every lane port (L + 1000 k, k = 1..N) of
//       ROBOT_SIDE, and to the LCM group on those ports. Prints one line per kind with the count.
// Forged messages are recognisable: wrench_t with torque[0] = 9, estop_t with source "attacker".
#include <arpa/inet.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <vector>

#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/udp.hpp"
#include "tools/bridge/datagram.hpp"
#include "tools/bridge/secure_link.hpp"
#include "tp/estop_t.hpp"
#include "tp/wrench_t.hpp"

namespace {

using Bytes = std::vector<uint8_t>;

int Capture(int port, const std::string& out) {
  const int fd = socket(AF_INET, SOCK_RAW, IPPROTO_UDP);
  if (fd < 0) throw std::runtime_error("raw socket: " + std::string(strerror(errno)) + " (needs root)");
  timeval tv{0, 100000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  std::ofstream f(out, std::ios::binary);
  std::vector<uint8_t> buf(70000);
  int kept = 0;
  while (!tp::StopRequested()) {
    const ssize_t n = recv(fd, buf.data(), buf.size(), 0);
    if (n < static_cast<ssize_t>(sizeof(iphdr) + sizeof(udphdr))) continue;
    const auto* ip = reinterpret_cast<const iphdr*>(buf.data());
    const size_t ihl = static_cast<size_t>(ip->ihl) * 4;
    const auto* udp = reinterpret_cast<const udphdr*>(buf.data() + ihl);
    if (ntohs(udp->dest) != port || static_cast<size_t>(n) <= ihl + sizeof(udphdr)) continue;
    const uint32_t len = static_cast<uint32_t>(n - static_cast<ssize_t>(ihl + sizeof(udphdr)));
    f.write(reinterpret_cast<const char*>(&len), sizeof(len));
    f.write(reinterpret_cast<const char*>(buf.data() + ihl + sizeof(udphdr)), len);
    f.flush();
    ++kept;
  }
  close(fd);
  std::printf("captured %d datagrams\n", kept);
  return 0;
}

std::vector<Bytes> ReadCapture(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<Bytes> out;
  uint32_t len = 0;
  while (f.read(reinterpret_cast<char*>(&len), sizeof(len))) {
    Bytes d(len);
    if (!f.read(reinterpret_cast<char*>(d.data()), len)) break;
    out.push_back(std::move(d));
  }
  return out;
}

// UDP datagrams with a forged source address (IP header written here: IP_HDRINCL).
class Spoofer {
 public:
  Spoofer(const std::string& from, const std::string& to, int port) : port_(port) {
    fd_ = socket(AF_INET, SOCK_RAW, IPPROTO_RAW);
    if (fd_ < 0) throw std::runtime_error("raw socket: " + std::string(strerror(errno)) + " (needs root)");
    inet_pton(AF_INET, from.c_str(), &from_);
    dst_.sin_family = AF_INET;
    inet_pton(AF_INET, to.c_str(), &dst_.sin_addr);
  }
  ~Spoofer() { close(fd_); }
  void Send(const Bytes& payload) {
    Bytes pkt(sizeof(iphdr) + sizeof(udphdr) + payload.size());
    auto* ip = reinterpret_cast<iphdr*>(pkt.data());
    ip->version = 4;
    ip->ihl = 5;
    ip->ttl = 16;
    ip->protocol = IPPROTO_UDP;
    ip->saddr = from_.s_addr;
    ip->daddr = dst_.sin_addr.s_addr;
    ip->tot_len = htons(static_cast<uint16_t>(pkt.size()));
    auto* udp = reinterpret_cast<udphdr*>(pkt.data() + sizeof(iphdr));
    udp->source = htons(static_cast<uint16_t>(port_));
    udp->dest = htons(static_cast<uint16_t>(port_));
    udp->len = htons(static_cast<uint16_t>(sizeof(udphdr) + payload.size()));
    udp->check = 0;  // optional in IPv4
    std::memcpy(pkt.data() + sizeof(iphdr) + sizeof(udphdr), payload.data(), payload.size());
    if (sendto(fd_, pkt.data(), pkt.size(), 0, reinterpret_cast<const sockaddr*>(&dst_), sizeof(dst_)) ==
        static_cast<ssize_t>(pkt.size())) {
      ++sent_;
    }
    usleep(200);  // a burst, not a flood: the point is what gets through, not the queue
  }
  int sent() const { return sent_; }

 private:
  int fd_ = -1, port_, sent_ = 0;
  in_addr from_{};
  sockaddr_in dst_{};
};

template <class Msg>
Bytes Encode(const Msg& m) {
  Bytes b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

Bytes HandTarget() {
  tp::wrench_t w{};
  w.seq = 1'000'000;
  w.torque[0] = 9;
  w.force[0] = 300;
  w.valid = true;
  return Encode(w);
}
Bytes EstopRelease() {
  // A released state in the name of the operator's station, with releases and enables to spare.
  tp::estop_t e{};
  e.seq = 1'000'000;
  e.instance = tp::NowUtime() + 3'600'000'000;  // "restarted" an hour from now
  e.source = "operator";
  e.kind = tp::estop_t::STATE;
  e.engaged = false;
  e.release_count = 1000;
  e.enable_count = 1000;
  e.period_s = 0.05;
  e.reason = "forged release";
  return Encode(e);
}

// LCM's short-message datagram (LC02): magic, sequence number, channel, NUL, payload.
Bytes LcmDatagram(const std::string& channel, const Bytes& payload) {
  Bytes d(8 + channel.size());
  const uint8_t header[8] = {0x4c, 0x43, 0x30, 0x32, 0, 0, 0, 1};
  std::copy(header, header + 8, d.begin());
  std::copy(channel.begin(), channel.end(), d.begin() + 8);
  d.push_back(0);
  d.insert(d.end(), payload.begin(), payload.end());
  return d;
}

Bytes PlainBridgeDatagram(const std::string& channel, const Bytes& payload, uint64_t seq) {
  tp::bridge::DatagramHeader h;
  h.sender_id = 0x5eed;
  h.link_seq = seq;
  h.flags = tp::bridge::kFlagEvent;
  Bytes d(tp::bridge::kHeaderBytes + channel.size() + payload.size());
  const int n = tp::bridge::EncodeDatagram(h, channel, payload.data(), static_cast<int>(payload.size()),
                                           d.data(), static_cast<int>(d.size()));
  d.resize(static_cast<size_t>(std::max(n, 0)));
  return d;
}

int Attack(const std::string& capture, const std::string& target, const std::string& spoof,
           int bridge_port, const std::string& lcm_host, int lcm_port, int lanes,
           const std::string& robot_key) {
  const std::vector<Bytes> captured = ReadCapture(capture);
  Spoofer link(spoof, target, bridge_port);
  for (const Bytes& d : captured) link.Send(d);
  std::printf("replayed %zu\n", captured.size());
  std::mt19937 rng(3);
  for (Bytes d : captured) {
    d[rng() % d.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    link.Send(d);
  }
  std::printf("altered %zu\n", captured.size());
  // A key pair of its own that knows the robot's public key: HELLOs and made-up DATA.
  tp::bridge::SecureLink own(tp::bridge::GenerateSiteKeys(), tp::bridge::ParsePublicKey(robot_key, "--robot-key"),
                             {}, tp::NowUtime(), 0);
  int forged = 0;
  for (int i = 0; i < 20; ++i) {
    Bytes h(tp::bridge::SecureLink::kHelloBytes);
    h.resize(static_cast<size_t>(own.Hello(i * 1.0, h.data(), static_cast<int>(h.size()))));
    if (!h.empty()) link.Send(h), ++forged;
  }
  for (const Bytes& d : captured) {
    if (d.size() < 40 || d[5] != 2) continue;  // DATA: keep the key id and counter, invent the rest
    Bytes f = d;
    f[23] ^= 0x40;  // a counter ahead of the window
    for (size_t k = 24; k < f.size(); ++k) f[k] = static_cast<uint8_t>(rng());
    link.Send(f);
    ++forged;
  }
  std::printf("forged %d\n", forged);
  link.Send(PlainBridgeDatagram("HAPTIC_LEFT_STATE", HandTarget(), 1u << 20));
  link.Send(PlainBridgeDatagram("TP_ESTOP", EstopRelease(), (1u << 20) + 1));
  std::printf("plain 2\n");
  // Straight at LCM: its port and every lane's, by unicast to the robot's host and to the group.
  tp::UdpOptions send_only;
  send_only.bind = false;
  tp::UdpSocket lcm_socket(send_only);
  int lcm_sent = 0;
  for (const char* group_or_host : {lcm_host.c_str(), "239.255.76.67"}) {
    for (int k = 0; k <= lanes; ++k) {
      const tp::UdpEndpoint to = tp::ResolveUdp(group_or_host, lcm_port + 1000 * k, "LCM host");
      for (const Bytes& d : {LcmDatagram("HAPTIC_LEFT_STATE", HandTarget()), LcmDatagram("TP_ESTOP", EstopRelease())}) {
        if (lcm_socket.SendTo(to, d.data(), d.size())) ++lcm_sent;
      }
    }
  }
  std::printf("lcm %d\n", lcm_sent);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Attacks the robot's host for the security tests"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  app.require_subcommand(1);
  auto* cap = app.add_subcommand("capture", "record datagrams to a port until SIGTERM");
  auto* atk = app.add_subcommand("attack", "replay, alter, forge");
  int port = 0, lcm_port = 7667, lanes = 14;
  std::string out, capture, target, spoof, lcm_host, robot_key;
  cap->add_option("--port", port)->required();
  cap->add_option("--out", out)->required();
  atk->add_option("--capture", capture)->required();
  atk->add_option("--target", target)->required();
  atk->add_option("--spoof", spoof)->required();
  atk->add_option("--bridge-port", port)->required();
  atk->add_option("--lcm-host", lcm_host)->required();
  atk->add_option("--lcm-port", lcm_port);
  atk->add_option("--lanes", lanes);
  atk->add_option("--robot-key", robot_key)->required();
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (cap->parsed()) return Capture(port, out);
    return Attack(capture, target, spoof, port, lcm_host, lcm_port, lanes, robot_key);
  });
}
