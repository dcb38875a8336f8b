// The lanes' LCM datagram reassembly (common/runtime/lcm_datagram.hpp), fed a sequence of
// datagrams cut from the input (a length byte, then that many bytes; a sender byte picks one of
// two senders). An independent model of the fragments fed decides what a delivered message must
// be: the bodies of its fragments' first copies, in index order, exactly covering the message,
// under the first fragment's channel. Any other delivered byte (stale, overlapped, renamed) aborts.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "common/runtime/lcm_datagram.hpp"

namespace {

uint32_t U32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

struct Model {  // the message in reassembly, as the fragments fed say
  bool active = false;
  uint32_t seqno = 0, size = 0, from = 0;
  uint16_t count = 0;
  std::map<uint16_t, std::pair<uint32_t, std::vector<uint8_t>>> bodies;  // index -> offset, body
  std::string channel;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tp::LcmDatagramAssembler a;
  Model m;
  size_t k = 0;
  while (k + 2 <= size) {
    const uint32_t from = data[k] & 1;
    const size_t n = std::min<size_t>(data[k + 1], size - k - 2);
    const uint8_t* d = data + k + 2;
    k += 2 + n;
    tp::LcmDatagramAssembler::Message out;
    const char* why = nullptr;
    const bool done = a.Take(d, n, from, 7, &out, &why);
    const bool fragment = n >= 8 && U32(d) == 0x4c433033;
    if (!fragment) {
      if (done && (out.size < 0 || out.channel->empty() || out.channel->size() > 63)) std::abort();
      continue;
    }
    if (why != nullptr) {  // a rejected fragment abandons the message in reassembly
      if (done) std::abort();
      m.active = false;
      continue;
    }
    const uint32_t seqno = U32(d + 4), total = U32(d + 8), offset = U32(d + 12);
    const uint16_t index = static_cast<uint16_t>((d[16] << 8) | d[17]), count = static_cast<uint16_t>((d[18] << 8) | d[19]);
    if (!m.active || m.seqno != seqno || m.size != total || m.count != count || m.from != from) {
      m = Model{true, seqno, total, from, count, {}, ""};
    }
    if (m.bodies.count(index) == 0) {
      const uint8_t* body = d + 20;
      size_t body_n = n - 20;
      if (index == 0) {
        const size_t len = std::strlen(reinterpret_cast<const char*>(body));  // a NUL is there (accepted)
        m.channel.assign(reinterpret_cast<const char*>(body), len);
        body += len + 1;
        body_n -= len + 1;
      }
      m.bodies[index] = {offset, std::vector<uint8_t>(body, body + body_n)};
    }
    if (m.bodies.size() < count) {
      if (done) std::abort();  // delivered before every fragment came
      continue;
    }
    m.active = false;
    std::vector<uint8_t> expect;
    bool tiles = true;
    for (const auto& [i, ob] : m.bodies) {
      tiles = tiles && ob.first == expect.size();
      expect.insert(expect.end(), ob.second.begin(), ob.second.end());
    }
    tiles = tiles && expect.size() == total;
    if (done != tiles) std::abort();
    if (done && (*out.channel != m.channel || out.size != static_cast<int>(expect.size()) ||
                 std::memcmp(out.data, expect.data(), expect.size()) != 0)) {
      std::abort();
    }
  }
  return 0;
}
