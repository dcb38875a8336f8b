// The kernel channel filter (channel_filter.hpp) on real UDP multicast sockets, and the udpm bus
// that receives through it (udpm_bus.hpp). Ports 7701-7708, ttl 0.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/runtime/channel_filter.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/lanes.hpp"
#include "common/runtime/test/raw_sender.hpp"
#include "common/runtime/udpm_bus.hpp"

namespace tp {
namespace {

const char* kGroup = "239.255.76.67";
std::string Url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }

// An LCM short datagram (LC02) of `channel` with `payload`, as LCM writes it.
std::vector<uint8_t> Short(const std::string& channel, const std::vector<uint8_t>& payload, uint32_t seq = 1) {
  std::vector<uint8_t> d = {'L', 'C', '0', '2', static_cast<uint8_t>(seq >> 24), static_cast<uint8_t>(seq >> 16),
                            static_cast<uint8_t>(seq >> 8), static_cast<uint8_t>(seq)};
  d.insert(d.end(), channel.begin(), channel.end());
  d.push_back(0);
  d.insert(d.end(), payload.begin(), payload.end());
  return d;
}

// Fragment `index` of `count` of an LC03 message of `size` bytes: fragment 0 carries the channel.
std::vector<uint8_t> Fragment(uint32_t seq, uint32_t size, uint32_t offset, uint16_t index, uint16_t count,
                              const std::string& channel, const std::vector<uint8_t>& body) {
  std::vector<uint8_t> d = {'L', 'C', '0', '3'};
  for (uint32_t v : {seq, size, offset}) {
    for (int s = 24; s >= 0; s -= 8) d.push_back(static_cast<uint8_t>(v >> s));
  }
  for (uint16_t v : {index, count}) {
    d.push_back(static_cast<uint8_t>(v >> 8));
    d.push_back(static_cast<uint8_t>(v));
  }
  if (index == 0) {
    d.insert(d.end(), channel.begin(), channel.end());
    d.push_back(0);
  }
  d.insert(d.end(), body.begin(), body.end());
  return d;
}

using testutil::RawSender;

// A socket joined to the group's `port` that carries `program`: what the filter lets through is
// what recv() returns.
class FilteredSocket {
 public:
  FilteredSocket(int port, const std::vector<sock_filter>& program) : socket_(Options(port, program)) {}
  // The next datagram the filter admitted (empty after 5 s without one: a datagram that should
  // arrive and does not fails the test, never hangs it).
  std::vector<uint8_t> Next() const {
    std::vector<uint8_t> d(70000);
    const long n = socket_.Wait(5.0) ? socket_.Receive(d.data(), d.size()) : 0;
    d.resize(n > 0 ? static_cast<size_t>(n) : 0);
    return d;
  }
  // Whatever else is queued now.
  std::vector<std::vector<uint8_t>> Rest() const {
    std::vector<std::vector<uint8_t>> out;
    std::vector<uint8_t> d(70000);
    long n;
    while ((n = socket_.Receive(d.data(), d.size())) >= 0) out.emplace_back(d.begin(), d.begin() + n);
    return out;
  }
  int fd() const { return socket_.fd(); }

 private:
  static UdpOptions Options(int port, const std::vector<sock_filter>& program) {
    UdpOptions o;
    o.port = port;
    o.multicast_group = kGroup;
    o.reuse_port = true;
    o.before_bind = [program](int fd) { EXPECT_TRUE(AttachFilter(fd, program)) << strerror(errno); };
    return o;
  }
  mutable UdpSocket socket_;
};

// Sends each of `rejected`, then `marker`, and checks the socket gets the marker first and
// nothing else: the kernel dropped every one of `rejected` (datagrams of one sender arrive in
// order on the loopback, so whatever got through would be queued before the marker).
void ExpectOnlyMarker(const FilteredSocket& socket, const RawSender& sender,
                      const std::vector<std::vector<uint8_t>>& rejected, const std::vector<uint8_t>& marker) {
  for (const auto& d : rejected) sender.Send(d);
  sender.Send(marker);
  EXPECT_EQ(socket.Next(), marker) << "a datagram the filter should drop reached the socket";
  EXPECT_TRUE(socket.Rest().empty());
}

// The payload starts 8 bytes into what a UDP socket's filter sees (after the UDP header): a
// filter built on that offset admits the named channels, byte for byte.
TEST(ChannelFilter, AdmitsTheDatagramsOfTheChannelsItNames) {
  FilteredSocket socket(7701, ChannelFilterProgram({"HAPTIC_LEFT_STATE", "REMOTE_STATE"}));
  RawSender sender(7701);
  for (const auto& d : {Short("HAPTIC_LEFT_STATE", {1, 2, 3}), Short("REMOTE_STATE", {4}),
                        Short("HAPTIC_LEFT_STATE", {})}) {
    sender.Send(d);
    EXPECT_EQ(socket.Next(), d);
  }
}

// A channel that is not named never reaches the socket; nor does a prefix or an extension of a
// named one (the NUL after the name is compared), a datagram that is no LCM message, or one too
// short to hold the name.
TEST(ChannelFilter, DropsEveryOtherChannelPrefixesAndNonLcmDatagramsInTheKernel) {
  FilteredSocket socket(7702, ChannelFilterProgram({"HAPTIC_LEFT", "HAPTIC_RIGHT_STATE"}));
  RawSender sender(7702);
  std::vector<uint8_t> truncated = Short("HAPTIC_LEFT", {});
  truncated.resize(truncated.size() - 1);  // the name without its NUL: the filter's load runs off the end
  const std::vector<uint8_t> bad_magic = {'X', 'C', '0', '2', 0, 0, 0, 1, 'H', 'A', 'P', 0};
  ExpectOnlyMarker(socket, sender,
                   {Short("HAPTIC_LEFT_STATE", {1}), Short("HAPTIC_LEF", {1}), Short("HAPTIC_RIGHT", {1}),
                    Short("HAPTIC_RIGHT_STATEX", {1}), Short("TP_HEARTBEAT", {1}), Short("haptic_left", {1}),
                    truncated, bad_magic, {'L', 'C', '0'}},
                   Short("HAPTIC_LEFT", {9}));
  ExpectOnlyMarker(socket, sender, {Short("HAPTIC_LEFT_", {})}, Short("HAPTIC_RIGHT_STATE", {}));
}

// Names of every length up to LCM's 63 characters: each one's tail (4, 2 or 1 bytes with the
// NUL) is compared, with and without a payload after it.
TEST(ChannelFilter, TellsApartNamesOfEveryLengthThatDifferInTheirLastCharacter) {
  for (size_t len = 1; len <= 63; ++len) {
    SCOPED_TRACE(len);
    const std::string name(len, 'A');
    std::string other = name;
    other.back() = 'B';
    FilteredSocket socket(7703, ChannelFilterProgram({name}));
    RawSender sender(7703);
    ExpectOnlyMarker(socket, sender, {Short(other, {}), Short(other, {1, 2, 3}), Short(name + "A", {})},
                     Short(name, len % 2 ? std::vector<uint8_t>{} : std::vector<uint8_t>{7}));
  }
}

// Only fragment 0 of a long message names its channel: every fragment is admitted (the reader
// reassembles and drops what it did not subscribe to). No channel drops every short message.
TEST(ChannelFilter, AdmitsEveryFragmentAndWithoutChannelsNoShortMessage) {
  FilteredSocket socket(7704, ChannelFilterProgram({}));
  RawSender sender(7704);
  const auto first = Fragment(3, 4, 0, 0, 2, "ANY", {1, 2});
  const auto second = Fragment(3, 4, 2, 1, 2, "", {3, 4});
  ExpectOnlyMarker(socket, sender, {Short("ANY", {1})}, first);
  sender.Send(second);
  EXPECT_EQ(socket.Next(), second);
}

// A new program replaces the old one for the datagrams that arrive after it.
TEST(ChannelFilter, AReplacedProgramTakesEffectAtOnce) {
  FilteredSocket socket(7705, ChannelFilterProgram({"A"}));
  RawSender sender(7705);
  ExpectOnlyMarker(socket, sender, {Short("B", {1})}, Short("A", {1}));
  ASSERT_TRUE(AttachFilter(socket.fd(), ChannelFilterProgram({"B"})));
  ExpectOnlyMarker(socket, sender, {Short("A", {2})}, Short("B", {2}));
  ASSERT_TRUE(AttachFilter(socket.fd(), AcceptAllProgram()));
  const std::vector<uint8_t> junk = {1, 2, 3};
  sender.Send(junk);
  EXPECT_EQ(socket.Next(), junk);
}

TEST(ChannelFilter, RefusesAProgramBeyondTheKernelsLimit) {
  std::vector<std::string> names;
  for (int i = 0; i < 400; ++i) names.push_back("CHANNEL_NUMBER_" + std::to_string(i));
  EXPECT_THROW(ChannelFilterProgram(names), std::length_error);
  names.resize(100);
  EXPECT_LE(ChannelFilterProgram(names).size(), static_cast<size_t>(BPF_MAXINSNS));
}

// --- the bus ------------------------------------------------------------------------------------

// Dispatches `bus` until `done` or 5 s.
template <typename Done>
void HandleUntil(Bus& bus, Done done) {
  const double deadline = MonotonicSeconds() + 5.0;
  while (!done() && MonotonicSeconds() < deadline) bus.Handle(10);
}

// The default udpm URL opens the filtered bus; filter=0 LCM's own receive, on the same port.
TEST(UdpmBus, IsTheBusOfAPlainUdpmUrlAndFilterZeroIsLcmsOwn) {
  auto bus = MakeLcmBus(Url(7706), false);
  EXPECT_NE(dynamic_cast<UdpmBus*>(bus.get()), nullptr);
  EXPECT_EQ(bus->url(), Url(7706));
  auto plain = MakeLcmBus(Url(7706) + "&filter=0", false);
  EXPECT_NE(dynamic_cast<LcmBus*>(plain.get()), nullptr);
  EXPECT_EQ(plain->url(), Url(7706));  // what LCM opened: our option stripped
  EXPECT_THROW(MakeLcmBus(Url(7706) + "&filter=maybe", false), std::invalid_argument);
  EXPECT_NE(dynamic_cast<LcmBus*>(MakeLcmBus("memq://", false).get()), nullptr);
}

// A process' bus reads only the datagrams of its channels: of a stream of other channels and a
// prefix-named one, the socket takes nothing (counted by the bus), and its own channel arrives.
// Every channel travels on the one port: a plain LCM bus there (what lcm-spy and lcm-logger are)
// hears them all.
TEST(UdpmBus, ReadsOnlyItsChannelsWhileEveryChannelIsOnTheOnePort) {
  UdpmBus bus(Url(7707), Url(7707), kGroup, 7707);
  auto upstream = MakeLcmBus(Url(7707) + "&filter=0", false);
  std::atomic<int> upstream_heard{0};
  upstream->Subscribe(".*", [&](const std::string&, const void*, int, double) { ++upstream_heard; });
  BusThread upstream_thread(*upstream);
  std::vector<std::string> got;
  bus.Subscribe("HAPTIC_LEFT", [&](const std::string& c, const void*, int, double) { got.push_back(c); });
  auto sender = MakeLcmBus(Url(7707), false);
  const uint8_t bytes[4] = {1, 2, 3, 4};
  for (int i = 0; i < 100; ++i) {
    sender->Publish("HAPTIC_LEFT_STATE", bytes, sizeof(bytes));
    sender->Publish(channels::kTrackingBodies, bytes, sizeof(bytes));
  }
  sender->Publish("HAPTIC_LEFT", bytes, sizeof(bytes));
  HandleUntil(bus, [&] { return !got.empty(); });
  bus.Handle(0);
  EXPECT_EQ(got, std::vector<std::string>{"HAPTIC_LEFT"});
  EXPECT_EQ(bus.datagrams_read(), 1) << "datagrams of channels not subscribed reached the process";
  const double deadline = MonotonicSeconds() + 5.0;
  while (upstream_heard < 201 && MonotonicSeconds() < deadline) bus.Handle(10);
  EXPECT_EQ(upstream_heard.load(), 201) << "the one port must carry every channel";
}

// Subscribing and unsubscribing rebuild the filter: a channel is read from its subscription on
// and no longer once unsubscribed; a pattern admits everything.
TEST(UdpmBus, ASubscriptionChangeTakesEffect) {
  UdpmBus bus(Url(7708), Url(7708), kGroup, 7708);
  RawSender sender(7708);
  std::vector<std::string> got;
  const auto record = [&](const std::string& c, const void*, int, double) { got.push_back(c); };
  const int a = bus.Subscribe("A", record);
  sender.Send(Short("B", {1}));
  sender.Send(Short("A", {1}));
  HandleUntil(bus, [&] { return got.size() >= 1; });
  EXPECT_EQ(got, std::vector<std::string>{"A"});
  EXPECT_EQ(bus.datagrams_read(), 1);
  bus.Subscribe("B", record);
  bus.Unsubscribe(a);
  sender.Send(Short("A", {2}));
  sender.Send(Short("B", {2}));
  HandleUntil(bus, [&] { return got.size() >= 2; });
  EXPECT_EQ(got, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(bus.datagrams_read(), 2) << "an unsubscribed channel still reached the process";
  bus.Subscribe("C|D", record);
  sender.Send(Short("A", {3}));
  sender.Send(Short("D", {3}));
  HandleUntil(bus, [&] { return got.size() >= 3; });
  EXPECT_EQ(got, (std::vector<std::string>{"A", "B", "D"}));
  EXPECT_EQ(bus.datagrams_read(), 4) << "a pattern reads everything (and matches it here)";
}

// A message longer than one datagram (LCM 1.5 fragments above ~64 kB) arrives whole from upstream
// LCM; fragments of two senders interleaved are put back together each; a fragmented message of
// a channel not subscribed is read (every fragment passes the filter) but not delivered.
TEST(UdpmBus, FragmentsStillReassembleAndInterleavedSendersAreKeptApart) {
  UdpmBus bus(Url(7706), Url(7706), kGroup, 7706);
  std::vector<std::pair<std::string, std::vector<uint8_t>>> got;
  bus.Subscribe("BIG", [&](const std::string& c, const void* d, int n, double) {
    got.emplace_back(c, std::vector<uint8_t>(static_cast<const uint8_t*>(d), static_cast<const uint8_t*>(d) + n));
  });
  auto upstream = MakeLcmBus(Url(7706) + "&filter=0", false);
  std::vector<uint8_t> big(100000);  // two fragments
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 13 + i / 256);
  ASSERT_TRUE(upstream->Publish("OTHER_BIG", big.data(), static_cast<int>(big.size())));
  HandleUntil(bus, [&] { return bus.datagrams_read() >= 2; });  // one message at a time in the socket buffer
  EXPECT_EQ(bus.datagrams_read(), 2);
  EXPECT_TRUE(got.empty());
  ASSERT_TRUE(upstream->Publish("BIG", big.data(), static_cast<int>(big.size())));
  HandleUntil(bus, [&] { return !got.empty(); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, "BIG");
  EXPECT_TRUE(got[0].second == big) << "the fragmented message did not arrive whole";
  got.clear();
  RawSender one(7706), two(7706);
  one.Send(Fragment(5, 4, 0, 0, 2, "BIG", {1, 2}));
  two.Send(Fragment(5, 4, 0, 0, 2, "BIG", {5, 6}));
  one.Send(Fragment(5, 4, 2, 1, 2, "", {3, 4}));
  two.Send(Fragment(5, 4, 2, 1, 2, "", {7, 8}));
  HandleUntil(bus, [&] { return got.size() >= 2; });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].second, (std::vector<uint8_t>{1, 2, 3, 4}));
  EXPECT_EQ(got[1].second, (std::vector<uint8_t>{5, 6, 7, 8}));
}

// The socket is bound to the group with IP_MULTICAST_ALL off (docs/security.md): a datagram sent
// by unicast to the host's port is never taken, one to the group is.
TEST(UdpmBus, TakesNoUnicastToItsPort) {
  UdpmBus bus(Url(7705), Url(7705), kGroup, 7705);
  std::vector<std::vector<uint8_t>> got;
  bus.Subscribe("HAPTIC_LEFT_STATE", [&](const std::string&, const void* d, int n, double) {
    got.emplace_back(static_cast<const uint8_t*>(d), static_cast<const uint8_t*>(d) + n);
  });
  RawSender sender(7705);
  sender.SendUnicast(Short("HAPTIC_LEFT_STATE", {66}));
  sender.Send(Short("HAPTIC_LEFT_STATE", {1}));
  HandleUntil(bus, [&] { return !got.empty(); });
  bus.Handle(0);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], std::vector<uint8_t>{1});
}

}  // namespace
}  // namespace tp
