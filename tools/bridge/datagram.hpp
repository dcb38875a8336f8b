#pragma once
// The tp-bridge datagram: one LCM message (or a link ping/pong) per UDP datagram.
//
//   offset size  field
//        0    4  magic "TPBR"
//        4    1  version (1)
//        5    1  type: 1 DATA, 2 PING, 3 PONG
//        6    1  flags: bit 0 EVENT (deliver even if older than what was delivered on the channel)
//        7    1  channel_len: DATA 1..63 (LCM's limit), PING/PONG 0
//        8    4  sender_id: random per bridge start (a change means the peer restarted)
//       12    8  link_seq: +1 per datagram of this sender (event copies repeat it)
//       20    8  send_utime: sender wall clock at send [us since Unix epoch]
//       28    4  payload_len [B]
//       32    .  channel name (printable ASCII, no spaces), then the payload
// All integers big-endian (network order). PING/PONG payload: ping_id (u64), t_send_ns (i64, the
// pinger's monotonic clock); a PONG echoes the PING payload unchanged. The datagram must be exactly
// 32 + channel_len + payload_len bytes and at most kMaxDatagramBytes.
#include <cstdint>
#include <string_view>

namespace tp::bridge {

inline constexpr uint8_t kMagic[4] = {'T', 'P', 'B', 'R'};
inline constexpr uint8_t kVersion = 1;
inline constexpr int kHeaderBytes = 32;
inline constexpr int kMaxChannelBytes = 63;
inline constexpr int kMaxDatagramBytes = 65507;  // largest IPv4 UDP payload
inline constexpr int kPingPayloadBytes = 16;

enum class DatagramType : uint8_t { kData = 1, kPing = 2, kPong = 3 };
inline constexpr uint8_t kFlagEvent = 1;

struct DatagramHeader {
  DatagramType type = DatagramType::kData;
  uint8_t flags = 0;
  uint32_t sender_id = 0;
  uint64_t link_seq = 0;
  int64_t send_utime = 0;
};

// A parsed datagram; channel and payload point into the buffer that was decoded.
struct DatagramView {
  DatagramHeader header;
  std::string_view channel;
  const uint8_t* payload = nullptr;
  int payload_size = 0;
};

// True if `channel` is a name the bridge carries: 1..63 printable ASCII characters, no spaces.
bool ValidChannelName(std::string_view channel);

// Writes a datagram into out[0, capacity). Returns its size, or -1 if it does not fit in
// min(capacity, kMaxDatagramBytes) or the channel name is invalid for the type.
int EncodeDatagram(const DatagramHeader& header, std::string_view channel, const void* payload,
                   int payload_size, uint8_t* out, int capacity);

// Parses and validates a datagram. Returns nullptr on success, else a static string naming the
// reason (for counters and logs). Never throws, never allocates.
const char* DecodeDatagram(const uint8_t* data, int size, DatagramView* out);

// PING/PONG payload.
struct PingPayload {
  uint64_t ping_id = 0;
  int64_t t_send_ns = 0;
};
void EncodePing(const PingPayload& ping, uint8_t out[kPingPayloadBytes]);
PingPayload DecodePing(const uint8_t in[kPingPayloadBytes]);

}  // namespace tp::bridge
