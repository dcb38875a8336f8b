#pragma once
// `tp-log info`: what a session holds, per channel.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/lcmreflect/schema.hpp"
#include "tools/log/log_io.hpp"
#include "tools/log/session.hpp"

namespace tp::log {

struct ChannelInfo {
  std::string channel;
  std::vector<std::string> types;  // type names seen ("unknown 0x..." for unknown fingerprints)
  int64_t count = 0;
  int64_t bytes = 0;
  int64_t first_utime = 0, last_utime = 0;
  double rate_hz = 0;        // (count - 1) / (last - first)
  double max_gap_s = 0;      // longest time between two consecutive messages
  double max_gap_at_s = 0;   // when that gap began, seconds after the log's first event
  int64_t lost = 0;          // seq gaps (types with a leading seq member)
  int64_t reordered = 0;     // seq went backwards
  int64_t errors = 0;        // known type, payload does not decode
};

struct LogInfo {
  SessionPaths paths;
  std::optional<Manifest> manifest;
  int64_t events = 0;
  int64_t first_utime = 0, last_utime = 0;
  double duration_s = 0;
  int64_t file_bytes = 0;
  int64_t trailing_bytes = 0;   // incomplete event at the end (recorder killed mid-write)
  std::vector<ChannelInfo> channels;  // by channel name
};

// Reads the whole log once. Throws std::runtime_error when the session cannot be read.
LogInfo ComputeInfo(const SessionPaths& paths, const lcmreflect::TypeRegistry& types);
std::string InfoText(const LogInfo& info);
std::string InfoJson(const LogInfo& info);

}  // namespace tp::log
