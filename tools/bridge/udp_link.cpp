#include "tools/bridge/udp_link.hpp"

#include <stdexcept>

namespace tp::bridge {
namespace {

UdpEndpoint ResolvePeer(const std::string& host, int port) {
  try {
    return ResolveUdp(host, port, "peer");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("tp-bridge: cannot resolve ") + e.what() +
                             " (use an IPv4 address or a resolvable host name)");
  }
}

std::string ListenAddress(const std::string& configured, const UdpEndpoint& peer) {
  if (!configured.empty()) return configured;
  try {
    return RouteAddressTo(peer);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("tp-bridge: cannot choose a listen address: ") + e.what() +
                             "; set `listen: ADDRESS:PORT`");
  }
}

}  // namespace

UdpOptions UdpLink::Options(const std::string& listen_address, int listen_port) {
  UdpOptions o;
  o.bind_address = listen_address;
  o.port = listen_port;
  // Bigger buffers ride out bursts; the kernel caps them at net.core.{r,w}mem_max.
  o.receive_buffer = 4 << 20;
  o.send_buffer = 4 << 20;
  // DSCP EF (expedited forwarding): networks that honour it queue haptic traffic first.
  o.tos = 0xb8;
  o.bind_hint = "another bridge on this port? choose another `listen` port";
  return o;
}

UdpLink::UdpLink(const std::string& listen_address, int listen_port, const std::string& peer_host,
                 int peer_port)
    : peer_(ResolvePeer(peer_host, peer_port)),
      listen_address_(ListenAddress(listen_address, peer_)),
      socket_([&] {
        try {
          return UdpSocket(Options(listen_address_, listen_port));
        } catch (const std::runtime_error& e) {
          throw std::runtime_error(std::string("tp-bridge: listen: ") + e.what());
        }
      }()) {}

bool UdpLink::Send(const uint8_t* data, int size) {
  return socket_.SendTo(peer_, data, static_cast<size_t>(size));
}

int UdpLink::Receive(uint8_t* buf, int capacity, bool* from_peer) {
  UdpEndpoint from;
  const long n = socket_.Receive(buf, static_cast<size_t>(capacity), &from);
  if (n == UdpSocket::kNothing) return kNothing;
  if (n < 0) return kError;
  *from_peer = from == peer_;
  return static_cast<int>(n);
}

}  // namespace tp::bridge
