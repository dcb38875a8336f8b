#include "common/runtime/lcm_datagram.hpp"

#include <algorithm>
#include <cstring>

#include "common/runtime/big_endian.hpp"

namespace tp {
namespace {

constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr uint32_t kMagicLong = 0x4c433033;   // "LC03"

uint32_t U32(const uint8_t* p) { return static_cast<uint32_t>(LoadBigEndian(p, 4)); }
uint16_t U16(const uint8_t* p) { return static_cast<uint16_t>(LoadBigEndian(p, 2)); }

}  // namespace

bool LcmDatagramAssembler::Reject(const char* reason, const char** why) {
  *why = reason;
  return false;
}

bool LcmDatagramAssembler::Take(const uint8_t* p, size_t n, uint32_t from_addr, uint16_t from_port,
                                Message* out, const char** why) {
  *why = nullptr;
  if (n < 8) return Reject("shorter than a header", why);
  const uint32_t magic = U32(p);
  if (magic == kMagicLong) return TakeFragment(p, n, from_addr, from_port, out, why);
  if (magic != kMagicShort) return Reject("bad magic", why);
  const uint8_t* name = p + 8;
  const void* nul = std::memchr(name, 0, std::min(n - 8, kMaxChannel + 1));
  if (nul == nullptr) return Reject("no channel name", why);
  const size_t len = static_cast<size_t>(static_cast<const uint8_t*>(nul) - name);
  if (len == 0) return Reject("empty channel name", why);
  channel_.assign(reinterpret_cast<const char*>(name), len);
  out->channel = &channel_;
  out->data = name + len + 1;
  out->size = static_cast<int>(n - 8 - len - 1);
  return true;
}

bool LcmDatagramAssembler::TakeFragment(const uint8_t* p, size_t n, uint32_t from_addr,
                                        uint16_t from_port, Message* out, const char** why) {
  Partial& m = partial_;
  if (n < 20) return m.active = false, Reject("fragment shorter than its header", why);
  const uint32_t seqno = U32(p + 4), size = U32(p + 8), offset = U32(p + 12);
  const uint16_t index = U16(p + 16), count = U16(p + 18);
  if (size > kMaxMessage || count == 0 || count > kMaxFragments || index >= count) {
    return m.active = false, Reject("fragment header out of range", why);
  }
  if (!m.active || m.seqno != seqno || m.addr != from_addr || m.port != from_port || m.size != size ||
      m.fragments != count) {
    m.active = true;
    m.seqno = seqno;
    m.addr = from_addr;
    m.port = from_port;
    m.size = size;
    m.fragments = count;
    m.received = 0;
    m.channel.clear();
    if (m.data.size() < size) m.data.resize(size);  // grows once; not cleared per message
    m.have.assign(count, false);
    m.offset.assign(count, 0);
    m.length.assign(count, 0);
  }
  if (m.have[index]) return false;  // a duplicate (also of the first fragment: it renames nothing)
  const uint8_t* body = p + 20;
  size_t body_n = n - 20;
  if (index == 0) {
    const void* nul = std::memchr(body, 0, std::min(body_n, kMaxChannel + 1));
    if (nul == nullptr || nul == body) return m.active = false, Reject("first fragment without a channel name", why);
    const size_t len = static_cast<size_t>(static_cast<const uint8_t*>(nul) - body);
    m.channel.assign(reinterpret_cast<const char*>(body), len);
    body += len + 1;
    body_n -= len + 1;
  }
  if (offset > size || body_n > size - offset) return m.active = false, Reject("fragment beyond the message", why);
  std::memcpy(m.data.data() + offset, body, body_n);
  m.have[index] = true;
  m.offset[index] = offset;
  m.length[index] = static_cast<uint32_t>(body_n);
  if (++m.received < m.fragments) return false;
  m.active = false;
  if (!Tiles(m)) return Reject("fragments that overlap or leave a gap", why);
  out->channel = &m.channel;
  out->data = m.data.data();
  out->size = static_cast<int>(m.size);
  return true;
}

// The fragments, in index order (LCM's order), cover [0, size) exactly once.
bool LcmDatagramAssembler::Tiles(const Partial& m) {
  uint64_t next = 0;
  for (uint16_t i = 0; i < m.fragments; ++i) {
    if (m.offset[i] != next) return false;
    next += m.length[i];
  }
  return next == m.size;
}

}  // namespace tp
