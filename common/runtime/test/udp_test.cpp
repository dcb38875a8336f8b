#include "common/runtime/udp.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace tp {
namespace {

// UDP test ports of this module: 15000-15049.
UdpSocket Receiver(const std::string& address, int port, const std::string& group = "", bool reuse = false) {
  UdpOptions o;
  o.bind_address = address;
  o.port = port;
  o.multicast_group = group;
  o.reuse_port = reuse;
  return UdpSocket(o);
}

UdpSocket Sender(int multicast_ttl = 1) {
  UdpOptions o;
  o.bind = false;
  o.multicast_ttl = multicast_ttl;
  return UdpSocket(o);
}

std::string Next(UdpSocket& rx, UdpEndpoint* from = nullptr) {
  if (!rx.Wait(2.0)) return "<nothing>";
  char buf[256];
  const long n = rx.Receive(buf, sizeof(buf), from);
  return n < 0 ? "<error>" : std::string(buf, static_cast<size_t>(std::min<long>(n, sizeof(buf))));
}

std::string ErrorOf(const UdpOptions& o) {
  try {
    UdpSocket s(o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Udp, UnicastDatagramArrivesWholeWithItsSender) {
  UdpSocket rx = Receiver("127.0.0.1", 15001);
  UdpOptions o;
  o.bind_address = "127.0.0.1";
  UdpSocket tx(o);  // bound to a free port, so the sender's port is known
  const std::string msg = "fr 1\r\n6d 0\r\n";
  ASSERT_TRUE(tx.SendTo(ResolveUdp("127.0.0.1", 15001, "test"), msg.data(), msg.size()));
  UdpEndpoint from;
  EXPECT_EQ(Next(rx, &from), msg);
  EXPECT_EQ(from, (UdpEndpoint{0x7f000001, static_cast<uint16_t>(tx.port())}));
  EXPECT_EQ(from.ToString(), "127.0.0.1:" + std::to_string(tx.port()));
  char buf[8];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), UdpSocket::kNothing);  // nothing else pending, no block
}

TEST(Udp, AnEmptyDatagramIsNotNothing) {
  UdpSocket rx = Receiver("127.0.0.1", 15005);
  UdpSocket tx = Sender();
  ASSERT_TRUE(tx.SendTo({0x7f000001, 15005}, "", 0));
  ASSERT_TRUE(rx.Wait(2.0));
  char buf[8];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), 0);
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), UdpSocket::kNothing);
}

TEST(Udp, ReportsTheFullLengthOfADatagramLongerThanTheBuffer) {
  UdpSocket rx = Receiver("127.0.0.1", 15002);
  UdpSocket tx = Sender();
  const std::vector<char> big(3000, 'x');
  ASSERT_TRUE(tx.SendTo({0x7f000001, 15002}, big.data(), big.size()));
  ASSERT_TRUE(rx.Wait(2.0));
  char buf[100];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), 3000);
}

TEST(Udp, MulticastGroupReceivesOnThisHost) {
  UdpSocket rx = Receiver("0.0.0.0", 15003, "239.255.76.70");
  UdpSocket tx = Sender(0);
  ASSERT_TRUE(tx.SendTo(ResolveUdp("239.255.76.70", 15003, "test"), "fr 2\r\n", 6));
  EXPECT_EQ(Next(rx), "fr 2\r\n");
}

// Two sockets share a port (as LCM's processes do), each joined to its own group: each takes only
// its group's datagrams, since IP_MULTICAST_ALL is off.
TEST(Udp, ASocketTakesOnlyTheGroupItJoined) {
  UdpSocket a = Receiver("0.0.0.0", 15006, "239.255.76.71", true);
  UdpSocket b = Receiver("0.0.0.0", 15006, "239.255.76.72", true);
  UdpSocket tx = Sender(0);
  ASSERT_TRUE(tx.SendTo(ResolveUdp("239.255.76.72", 15006, "test"), "to b", 4));
  ASSERT_TRUE(tx.SendTo(ResolveUdp("239.255.76.71", 15006, "test"), "to a", 4));
  EXPECT_EQ(Next(a), "to a");
  EXPECT_EQ(Next(b), "to b");
  char buf[8];
  EXPECT_EQ(a.Receive(buf, sizeof(buf)), UdpSocket::kNothing);
  EXPECT_EQ(b.Receive(buf, sizeof(buf)), UdpSocket::kNothing);
}

TEST(Udp, DiscardDropsWhatIsQueued) {
  UdpSocket rx = Receiver("127.0.0.1", 15007);
  UdpSocket tx = Sender();
  ASSERT_TRUE(tx.SendTo({0x7f000001, 15007}, "old", 3));
  ASSERT_TRUE(rx.Wait(2.0));
  rx.Discard();
  ASSERT_TRUE(tx.SendTo({0x7f000001, 15007}, "new", 3));
  EXPECT_EQ(Next(rx), "new");
}

TEST(Udp, BeforeBindRunsOnTheSocketBeforeItIsBound) {
  UdpOptions o;
  o.bind_address = "127.0.0.1";
  int seen_fd = -1;
  o.before_bind = [&](int fd) { seen_fd = fd; };
  UdpSocket s(o);
  EXPECT_EQ(seen_fd, s.fd());
  EXPECT_GT(s.port(), 0);
}

TEST(Udp, BadAddressesFailAtSetUpWithAClearMessage) {
  UdpOptions port;
  port.port = 70000;
  EXPECT_NE(ErrorOf(port).find("port 70000 is outside 0..65535"), std::string::npos) << ErrorOf(port);
  UdpOptions unicast_group;
  unicast_group.multicast_group = "10.0.0.1";
  EXPECT_NE(ErrorOf(unicast_group).find("'10.0.0.1' is not a multicast address"), std::string::npos);
  UdpOptions no_host;
  no_host.bind_address = "no-such-host.invalid";
  EXPECT_NE(ErrorOf(no_host).find("bind address 'no-such-host.invalid' is not an IPv4 address"),
            std::string::npos);
  EXPECT_THROW(ResolveUdp("no-such-host.invalid", 1, "peer"), std::runtime_error);
}

TEST(Udp, ABindErrorNamesTheAddressAndTheHint) {
  UdpSocket taken = Receiver("127.0.0.1", 15008);
  UdpOptions o;
  o.bind_address = "127.0.0.1";
  o.port = 15008;
  o.bind_hint = "choose another udp.port";
  const std::string e = ErrorOf(o);
  EXPECT_NE(e.find("cannot bind UDP 127.0.0.1:15008"), std::string::npos) << e;
  EXPECT_NE(e.find("choose another udp.port"), std::string::npos) << e;
}

TEST(Udp, TheRouteToLoopbackIsLoopback) { EXPECT_EQ(RouteAddressTo({0x7f000001, 9}), "127.0.0.1"); }

}  // namespace
}  // namespace tp
