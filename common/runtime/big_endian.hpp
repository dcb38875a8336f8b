#pragma once
// Big-endian (network order) integers in byte buffers, for the wire formats parsed by hand: LCM's
// datagrams (lcm_datagram.cpp) and the bridge's (tools/bridge). n is 1..8 bytes.
#include <cstdint>

namespace tp {

inline uint64_t LoadBigEndian(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

inline void StoreBigEndian(uint8_t* p, uint64_t v, int n) {
  for (int i = n - 1; i >= 0; --i, v >>= 8) p[i] = static_cast<uint8_t>(v);
}

}  // namespace tp
