#include "common/runtime/udp.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace tp {
namespace {

// DTrack test ports of this module: 15000-15049.
TEST(Udp, UnicastDatagramArrivesWhole) {
  UdpReceiver rx("127.0.0.1", 15001);
  UdpSender tx("127.0.0.1", 15001);
  const std::string msg = "fr 1\r\n6d 0\r\n";
  ASSERT_TRUE(tx.Send(msg.data(), msg.size()));
  ASSERT_TRUE(rx.Wait(2.0));
  char buf[64];
  const long n = rx.Receive(buf, sizeof(buf));
  ASSERT_EQ(n, static_cast<long>(msg.size()));
  EXPECT_EQ(std::string(buf, n), msg);
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), 0);  // nothing else pending, does not block
}

TEST(Udp, ReportsTheFullLengthOfADatagramLongerThanTheBuffer) {
  UdpReceiver rx("127.0.0.1", 15002);
  UdpSender tx("127.0.0.1", 15002);
  const std::vector<char> big(3000, 'x');
  ASSERT_TRUE(tx.Send(big.data(), big.size()));
  ASSERT_TRUE(rx.Wait(2.0));
  char buf[100];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), 3000);
}

TEST(Udp, MulticastGroupReceivesOnThisHost) {
  UdpReceiver rx("0.0.0.0", 15003, "239.255.76.70");
  UdpSender tx("239.255.76.70", 15003, 0);
  const std::string msg = "fr 2\r\n";
  ASSERT_TRUE(tx.Send(msg.data(), msg.size()));
  ASSERT_TRUE(rx.Wait(2.0));
  char buf[64];
  EXPECT_EQ(rx.Receive(buf, sizeof(buf)), static_cast<long>(msg.size()));
}

TEST(Udp, BadAddressesFailAtSetUpWithAClearMessage) {
  EXPECT_THROW(UdpReceiver("0.0.0.0", 70000), std::runtime_error);
  EXPECT_THROW(UdpReceiver("0.0.0.0", 15004, "10.0.0.1"), std::runtime_error);  // not multicast
  EXPECT_THROW(UdpSender("no-such-host.invalid", 15004), std::runtime_error);
}

}  // namespace
}  // namespace tp
