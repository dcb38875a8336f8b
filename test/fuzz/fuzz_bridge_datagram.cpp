// tp-bridge's datagram decoder (its input from another network): any bytes are either rejected
// or give a valid channel name and a payload inside the datagram; an accepted datagram re-encodes
// to the same bytes.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tools/bridge/datagram.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 70000) return 0;
  tp::bridge::DatagramView v;
  if (tp::bridge::DecodeDatagram(data, static_cast<int>(size), &v) != nullptr) return 0;  // rejected
  // DATA names a channel; PING/PONG carry none and a fixed-size payload.
  if (v.header.type == tp::bridge::DatagramType::kData) {
    if (!tp::bridge::ValidChannelName(v.channel)) std::abort();
  } else if (!v.channel.empty() || v.payload_size != tp::bridge::kPingPayloadBytes) {
    std::abort();
  }
  if (v.payload_size < 0 || v.payload < data || v.payload + v.payload_size > data + size) std::abort();
  std::vector<uint8_t> out(size + 64);
  const int n = tp::bridge::EncodeDatagram(v.header, v.channel, v.payload, v.payload_size, out.data(),
                                           static_cast<int>(out.size()));
  if (n != static_cast<int>(size) || std::memcmp(out.data(), data, size) != 0) std::abort();
  return 0;
}
