#pragma once
// LCM's UDP datagrams without LCM: LC02 (a whole message) and LC03 (one fragment of a long one),
// parsed and put back together. This is what a lane reads from its own socket (lcm_bus.cpp).
//
//   LC02: magic "LC02", seqno u32, channel NUL-terminated (<= 63 bytes), payload
//   LC03: magic "LC03", seqno u32, size u32, offset u32, index u16, count u16, then the fragment
//         body; fragment 0 starts with the NUL-terminated channel
// One message is in reassembly at a time (a lane has one publisher): a fragment of another message
// (seqno, sender, size or count differ) starts over, and any rejected fragment abandons the message
// in reassembly. A message is delivered only when its fragments, in index order, cover it exactly
// once (no byte from an earlier message, none written twice); a duplicate fragment (also of the
// first, with another channel name) changes nothing. Never throws; allocates only while the
// buffer grows to the largest message seen (at most kMaxMessage).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tp {

class LcmDatagramAssembler {
 public:
  static constexpr size_t kMaxChannel = 63;          // LCM_MAX_CHANNEL_NAME_LENGTH
  // A lane carries small fixed-size messages (at most about 1 kB); these bounds keep what a forged
  // fragment can cost the control loop that reads the lane small.
  static constexpr uint32_t kMaxMessage = 256u << 10;
  static constexpr uint16_t kMaxFragments = 256;

  struct Message {
    const std::string* channel = nullptr;
    const uint8_t* data = nullptr;  // valid until the next call
    int size = 0;
  };

  // One datagram from sender (address, port). Returns true with *out set when it completes a
  // message. Otherwise *why is a static reason when the datagram was rejected, nullptr when it was
  // just a fragment (or a duplicate) of a message not complete yet.
  bool Take(const uint8_t* p, size_t n, uint32_t from_addr, uint16_t from_port, Message* out,
            const char** why);
  // Forgets the message in reassembly.
  void Reset() { partial_.active = false; }

 private:
  struct Partial {
    bool active = false;
    uint32_t seqno = 0, size = 0;
    uint16_t fragments = 0, received = 0;
    uint32_t addr = 0;
    uint16_t port = 0;
    std::string channel;
    std::vector<uint8_t> data;
    std::vector<bool> have;
    std::vector<uint32_t> offset, length;  // of each fragment received, by index
  };
  bool TakeFragment(const uint8_t* p, size_t n, uint32_t from_addr, uint16_t from_port, Message* out,
                    const char** why);
  bool Reject(const char* reason, const char** why);
  static bool Tiles(const Partial& m);

  Partial partial_;
  std::string channel_;  // of the last LC02 message
};

}  // namespace tp
