#include "tools/bridge/datagram.hpp"

#include <cstring>

#include "common/runtime/big_endian.hpp"

namespace tp::bridge {
namespace {

void Put32(uint8_t* p, uint32_t v) { StoreBigEndian(p, v, 4); }
void Put64(uint8_t* p, uint64_t v) { StoreBigEndian(p, v, 8); }
uint32_t Get32(const uint8_t* p) { return static_cast<uint32_t>(LoadBigEndian(p, 4)); }
uint64_t Get64(const uint8_t* p) { return LoadBigEndian(p, 8); }

}  // namespace

bool ValidChannelName(std::string_view channel) {
  if (channel.empty() || channel.size() > static_cast<size_t>(kMaxChannelBytes)) return false;
  for (char c : channel) {
    if (c < 0x21 || c > 0x7e) return false;
  }
  return true;
}

int EncodeDatagram(const DatagramHeader& h, std::string_view channel, const void* payload,
                   int payload_size, uint8_t* out, int capacity) {
  const bool data = h.type == DatagramType::kData;
  if (data ? !ValidChannelName(channel) : !channel.empty()) return -1;
  if (payload_size < 0 || (payload_size > 0 && payload == nullptr)) return -1;
  const long long total = kHeaderBytes + static_cast<long long>(channel.size()) + payload_size;
  if (total > kMaxDatagramBytes || total > capacity) return -1;
  std::memcpy(out, kMagic, 4);
  out[4] = kVersion;
  out[5] = static_cast<uint8_t>(h.type);
  out[6] = h.flags;
  out[7] = static_cast<uint8_t>(channel.size());
  Put32(out + 8, h.sender_id);
  Put64(out + 12, h.link_seq);
  Put64(out + 20, static_cast<uint64_t>(h.send_utime));
  Put32(out + 28, static_cast<uint32_t>(payload_size));
  std::memcpy(out + kHeaderBytes, channel.data(), channel.size());
  if (payload_size > 0) std::memcpy(out + kHeaderBytes + channel.size(), payload, payload_size);
  return static_cast<int>(total);
}

const char* DecodeDatagram(const uint8_t* d, int size, DatagramView* out) {
  if (size < kHeaderBytes) return "shorter than the header";
  if (size > kMaxDatagramBytes) return "oversized";
  if (std::memcmp(d, kMagic, 4) != 0) return "bad magic";
  if (d[4] != kVersion) return "unsupported version";
  const uint8_t type = d[5];
  if (type < 1 || type > 3) return "unknown type";
  const uint8_t flags = d[6];
  if ((flags & ~kFlagEvent) != 0) return "unknown flags";
  const int channel_len = d[7];
  const uint32_t payload_len = Get32(d + 28);
  if (static_cast<long long>(kHeaderBytes) + channel_len + payload_len != size) {
    return "lengths do not match the datagram size";
  }
  const auto t = static_cast<DatagramType>(type);
  const std::string_view channel(reinterpret_cast<const char*>(d + kHeaderBytes), channel_len);
  if (t == DatagramType::kData) {
    if (!ValidChannelName(channel)) return "invalid channel name";
  } else {
    if (channel_len != 0) return "ping/pong with a channel name";
    if (payload_len != kPingPayloadBytes) return "ping/pong payload of the wrong size";
  }
  out->header.type = t;
  out->header.flags = flags;
  out->header.sender_id = Get32(d + 8);
  out->header.link_seq = Get64(d + 12);
  out->header.send_utime = static_cast<int64_t>(Get64(d + 20));
  out->channel = channel;
  out->payload = d + kHeaderBytes + channel_len;
  out->payload_size = static_cast<int>(payload_len);
  return nullptr;
}

void EncodePing(const PingPayload& ping, uint8_t out[kPingPayloadBytes]) {
  Put64(out, ping.ping_id);
  Put64(out + 8, static_cast<uint64_t>(ping.t_send_ns));
}

PingPayload DecodePing(const uint8_t in[kPingPayloadBytes]) {
  return {Get64(in), static_cast<int64_t>(Get64(in + 8))};
}

}  // namespace tp::bridge
