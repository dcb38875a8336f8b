// The datagram format: byte layout as documented in datagram.hpp, round trips, rejection of every
// kind of malformed input.
#include "tools/bridge/datagram.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace tp::bridge {
namespace {

std::vector<uint8_t> Encode(const DatagramHeader& h, const std::string& channel,
                            const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out(kMaxDatagramBytes);
  const int n = EncodeDatagram(h, channel, payload.data(), static_cast<int>(payload.size()),
                               out.data(), static_cast<int>(out.size()));
  EXPECT_GT(n, 0);
  out.resize(n > 0 ? n : 0);
  return out;
}

TEST(DatagramTest, LaysOutTheHeaderAsDocumented) {
  DatagramHeader h;
  h.type = DatagramType::kData;
  h.flags = kFlagEvent;
  h.sender_id = 0x01020304;
  h.link_seq = 0x1112131415161718ull;
  h.send_utime = 0x2122232425262728ll;
  const auto d = Encode(h, "AB", {0xaa, 0xbb, 0xcc});
  const std::vector<uint8_t> expected = {
      'T', 'P', 'B', 'R', 1, 1, 1, 2,                     // magic, version, type, flags, channel_len
      0x01, 0x02, 0x03, 0x04,                             // sender_id
      0x11, 0x12, 0x13, 0x14, 0x15, 0x16, 0x17, 0x18,     // link_seq
      0x21, 0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x28,     // send_utime
      0, 0, 0, 3,                                         // payload_len
      'A', 'B', 0xaa, 0xbb, 0xcc};
  EXPECT_EQ(d, expected);
}

TEST(DatagramTest, RoundTripsDataAndPings) {
  DatagramHeader h;
  h.sender_id = 77;
  h.link_seq = 123456789;
  h.send_utime = -5;  // signed fields survive
  std::vector<uint8_t> payload(1000);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<uint8_t>(i * 7);
  const auto d = Encode(h, "HAPTIC_LEFT_STATE", payload);
  DatagramView v;
  ASSERT_EQ(DecodeDatagram(d.data(), static_cast<int>(d.size()), &v), nullptr);
  EXPECT_EQ(v.header.type, DatagramType::kData);
  EXPECT_EQ(v.header.flags, 0);
  EXPECT_EQ(v.header.sender_id, 77u);
  EXPECT_EQ(v.header.link_seq, 123456789u);
  EXPECT_EQ(v.header.send_utime, -5);
  EXPECT_EQ(v.channel, "HAPTIC_LEFT_STATE");
  ASSERT_EQ(v.payload_size, 1000);
  EXPECT_EQ(std::vector<uint8_t>(v.payload, v.payload + v.payload_size), payload);

  uint8_t ping[kPingPayloadBytes];
  EncodePing({42, -123456789012345}, ping);
  h.type = DatagramType::kPong;
  const auto p = Encode(h, "", std::vector<uint8_t>(ping, ping + kPingPayloadBytes));
  ASSERT_EQ(DecodeDatagram(p.data(), static_cast<int>(p.size()), &v), nullptr);
  EXPECT_EQ(v.header.type, DatagramType::kPong);
  const PingPayload back = DecodePing(v.payload);
  EXPECT_EQ(back.ping_id, 42u);
  EXPECT_EQ(back.t_send_ns, -123456789012345);
}

TEST(DatagramTest, EncodeRefusesWhatDoesNotFit) {
  std::vector<uint8_t> out(kMaxDatagramBytes + 100);
  const int cap = static_cast<int>(out.size());
  DatagramHeader h;
  const std::vector<uint8_t> big(kMaxDatagramBytes - kHeaderBytes - 1);  // + 2-byte channel: 1 too many
  EXPECT_EQ(EncodeDatagram(h, "AB", big.data(), static_cast<int>(big.size()), out.data(), cap), -1);
  EXPECT_EQ(EncodeDatagram(h, "A", big.data(), static_cast<int>(big.size()), out.data(), cap),
            kMaxDatagramBytes);
  EXPECT_EQ(EncodeDatagram(h, "ABC", big.data(), 10, out.data(), kHeaderBytes + 12), -1);
  EXPECT_EQ(EncodeDatagram(h, std::string(64, 'X'), big.data(), 1, out.data(), cap), -1);
  EXPECT_EQ(EncodeDatagram(h, std::string(63, 'X'), big.data(), 1, out.data(), cap),
            kHeaderBytes + 64);
  EXPECT_EQ(EncodeDatagram(h, "", big.data(), 1, out.data(), cap), -1);       // data needs a channel
  EXPECT_EQ(EncodeDatagram(h, "A B", big.data(), 1, out.data(), cap), -1);    // no spaces
  h.type = DatagramType::kPing;
  EXPECT_EQ(EncodeDatagram(h, "A", big.data(), 16, out.data(), cap), -1);     // pings have none
}

TEST(DatagramTest, RejectsEachKindOfMalformedDatagram) {
  DatagramHeader h;
  const auto good = Encode(h, "CH", {1, 2, 3, 4});
  DatagramView v;
  ASSERT_EQ(DecodeDatagram(good.data(), static_cast<int>(good.size()), &v), nullptr);
  auto reason = [&](std::vector<uint8_t> d) {
    const char* r = DecodeDatagram(d.data(), static_cast<int>(d.size()), &v);
    return std::string(r ? r : "accepted");
  };
  auto with = [&](int offset, uint8_t value) {
    auto d = good;
    d[offset] = value;
    return d;
  };
  EXPECT_EQ(reason(std::vector<uint8_t>(good.begin(), good.begin() + 31)), "shorter than the header");
  EXPECT_EQ(reason(with(0, 'X')), "bad magic");
  EXPECT_EQ(reason(with(4, 2)), "unsupported version");
  EXPECT_EQ(reason(with(5, 0)), "unknown type");
  EXPECT_EQ(reason(with(5, 4)), "unknown type");
  EXPECT_EQ(reason(with(6, 2)), "unknown flags");
  EXPECT_EQ(reason(with(7, 3)), "lengths do not match the datagram size");
  EXPECT_EQ(reason(with(31, 5)), "lengths do not match the datagram size");
  EXPECT_EQ(reason(with(28, 0x80)), "lengths do not match the datagram size");  // 2 GB claimed
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(reason(longer), "lengths do not match the datagram size");
  EXPECT_EQ(reason(with(32, ' ')), "invalid channel name");
  EXPECT_EQ(reason(with(33, 0x7f)), "invalid channel name");
  auto no_channel = with(7, 0);
  no_channel[31] = 6;  // keep the lengths consistent: the channel bytes become payload
  EXPECT_EQ(reason(no_channel), "invalid channel name");
  auto ping_with_channel = with(5, 2);
  EXPECT_EQ(reason(ping_with_channel), "ping/pong with a channel name");
  h.type = DatagramType::kPing;
  const auto short_ping = Encode(h, "", {1, 2, 3});
  EXPECT_EQ(reason(short_ping), "ping/pong payload of the wrong size");
  std::vector<uint8_t> huge(kMaxDatagramBytes + 1);
  EXPECT_EQ(reason(huge), "oversized");
}

TEST(DatagramTest, RandomBytesAndBitFlipsNeverBreakTheParser) {
  std::mt19937 rng(11);
  DatagramHeader h;
  const auto good = Encode(h, "REMOTE_LEFT_WRENCH", std::vector<uint8_t>(100, 9));
  DatagramView v;
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> d = good;
    if (i % 2 == 0) {
      d.resize(rng() % 200);
      for (auto& b : d) b = static_cast<uint8_t>(rng());
    } else {
      d[rng() % d.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    }
    if (DecodeDatagram(d.data(), static_cast<int>(d.size()), &v) == nullptr) {
      ++accepted;
      // Whatever is accepted is self-consistent and stays inside the buffer.
      EXPECT_EQ(kHeaderBytes + static_cast<int>(v.channel.size()) + v.payload_size,
                static_cast<int>(d.size()));
      EXPECT_GE(v.payload, d.data() + kHeaderBytes);
    }
  }
  // Flips in the sender id, seq, time and payload are not detectable by design (UDP has its own
  // checksum); flips in magic, version, type, flags and lengths are.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 10000);
}

}  // namespace
}  // namespace tp::bridge
