// The kernel-side channel filter: a classic BPF program over LCM's datagram header.
#include "common/runtime/channel_filter.hpp"

#include <sys/socket.h>

#include <set>
#include <stdexcept>

namespace tp {
namespace {

constexpr uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr uint32_t kMagicAt = kUdpHeaderBytes;
constexpr uint32_t kChannelAt = kUdpHeaderBytes + 8;  // after magic and seqno
constexpr size_t kMaxChannel = 63;                    // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr uint32_t kKeepAll = 0xFFFFFFFFu;            // a return value: keep the whole packet
constexpr uint32_t kDrop = 0;

sock_filter Stmt(uint16_t code, uint32_t k) { return sock_filter{code, 0, 0, k}; }
sock_filter Jeq(uint32_t k, uint8_t jt, uint8_t jf) {
  return sock_filter{static_cast<uint16_t>(BPF_JMP | BPF_JEQ | BPF_K), jt, jf, k};
}

// One comparison of the channel's bytes: a load of 4, 2 or 1 bytes (big-endian, as BPF loads)
// at UDP offset `at`.
struct Chunk {
  uint32_t at = 0;
  uint16_t size = 0;  // BPF_W, BPF_H or BPF_B
  uint32_t value = 0;
};

// The channel name and its NUL in the widest loads that fit (words, then a half word, a byte):
// a load past the packet's end would end the program with "drop", so none reads beyond the NUL.
std::vector<Chunk> Chunks(const std::string& name) {
  std::string bytes = name;
  bytes.push_back('\0');
  std::vector<Chunk> out;
  size_t i = 0;
  while (i < bytes.size()) {
    const size_t left = bytes.size() - i;
    const size_t width = left >= 4 ? 4 : left >= 2 ? 2 : 1;
    Chunk c;
    c.at = kChannelAt + static_cast<uint32_t>(i);
    c.size = width == 4 ? BPF_W : width == 2 ? BPF_H : BPF_B;
    for (size_t b = 0; b < width; ++b) c.value = (c.value << 8) | static_cast<uint8_t>(bytes[i + b]);
    out.push_back(c);
    i += width;
  }
  return out;
}

// The block that keeps an LC02 datagram of `name`: load and compare each chunk, any mismatch
// jumps past the block's final "keep" to the next block (at most 2 * 16 + 1 instructions, well
// inside a conditional jump's 8-bit offset).
void AppendChannelBlock(const std::string& name, std::vector<sock_filter>& prog) {
  const std::vector<Chunk> chunks = Chunks(name);
  const size_t n = chunks.size();
  for (size_t i = 0; i < n; ++i) {
    prog.push_back(Stmt(static_cast<uint16_t>(BPF_LD | chunks[i].size | BPF_ABS), chunks[i].at));
    // From the jeq at 2i+1 to the next block at 2n+1.
    prog.push_back(Jeq(chunks[i].value, 0, static_cast<uint8_t>(2 * (n - i) - 1)));
  }
  prog.push_back(Stmt(BPF_RET | BPF_K, kKeepAll));
}

}  // namespace

std::vector<sock_filter> ChannelFilterProgram(const std::vector<std::string>& channels) {
  std::vector<sock_filter> prog = {
      Stmt(BPF_LD | BPF_W | BPF_ABS, kMagicAt),  // magic (a datagram shorter than that: drop)
      Jeq(kMagicLong, 0, 1),
      Stmt(BPF_RET | BPF_K, kKeepAll),           // LC03: every fragment
      Jeq(kMagicShort, 1, 0),
      Stmt(BPF_RET | BPF_K, kDrop),              // neither LC02 nor LC03
  };
  const std::set<std::string> unique(channels.begin(), channels.end());
  for (const std::string& name : unique) {
    if (!name.empty() && name.size() <= kMaxChannel) AppendChannelBlock(name, prog);
  }
  prog.push_back(Stmt(BPF_RET | BPF_K, kDrop));  // an LC02 of no channel given
  if (prog.size() > BPF_MAXINSNS) {
    throw std::length_error("channel filter of " + std::to_string(unique.size()) + " channels needs " +
                            std::to_string(prog.size()) + " BPF instructions, more than the kernel's " +
                            std::to_string(BPF_MAXINSNS));
  }
  return prog;
}

std::vector<sock_filter> AcceptAllProgram() { return {Stmt(BPF_RET | BPF_K, kKeepAll)}; }

bool AttachFilter(int fd, const std::vector<sock_filter>& program) {
  sock_fprog fprog{};
  fprog.len = static_cast<unsigned short>(program.size());
  fprog.filter = const_cast<sock_filter*>(program.data());  // the kernel copies it
  return setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof(fprog)) == 0;
}

}  // namespace tp
