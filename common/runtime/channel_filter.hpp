#pragma once
// A kernel-side channel filter for LCM's UDP datagrams: a classic BPF socket filter
// (SO_ATTACH_FILTER) that admits to a UDP socket only the LCM messages of the channels given, so
// the datagrams of every other channel on the shared port are dropped in the kernel's receive path
// (softirq) and never wake a thread of the process.
//
// On a UDP socket the filter sees the packet from the UDP header on: the 8 header bytes, then the
// LCM datagram (LCM's UDP multicast protocol):
//   LC02 (a whole message): magic "LC02" at UDP offset 8, seqno at 12, the NUL-terminated channel
//        at 16, then the payload
//   LC03 (a fragment of a message longer than one datagram, over ~64 kB with LCM 1.5): magic "LC03"
//        at 8; only fragment 0 carries the channel, so every LC03 datagram is admitted and the
//        reader drops the fragments of channels it did not subscribe to after reassembly
// Anything else (another magic, shorter than an LC02 header) is dropped.
#include <linux/filter.h>

#include <string>
#include <vector>

namespace tp {

// Where the LCM datagram starts in what a UDP socket's filter sees (the UDP header's length).
inline constexpr unsigned kUdpHeaderBytes = 8;

// The program that admits LC02 datagrams whose channel is exactly one of `channels` (the name and
// its NUL compared, so HAPTIC_LEFT does not admit HAPTIC_LEFT_STATE) and every LC03 fragment.
// Empty, too long (over 63 bytes, LCM's limit) and duplicate names are skipped; no channel gives
// a program that drops every LC02 datagram. Throws std::length_error when the program would
// exceed the kernel's limit of BPF_MAXINSNS instructions (about 300 channels of 20 characters).
std::vector<sock_filter> ChannelFilterProgram(const std::vector<std::string>& channels);

// The program that admits every datagram (a subscription to a pattern: the reader matches it).
std::vector<sock_filter> AcceptAllProgram();

// Attaches `program` to socket `fd` (replacing the one attached before, atomically for the
// datagrams that arrive). Returns false with errno set when the kernel refuses it.
bool AttachFilter(int fd, const std::vector<sock_filter>& program);

}  // namespace tp
