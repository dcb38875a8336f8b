#pragma once
// Reading LCM event logs (the standard format lcm-logger and lcm-logplayer use), channel filters
// and session folders.
#include <cstdint>
#include <functional>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "common/runtime/log_parts.hpp"

namespace tp::log {

// The file names inside a session folder.
inline constexpr const char* kLogFileName = "log.lcm";
inline constexpr const char* kManifestFileName = "manifest.yaml";

// The files of one event log in order (common/runtime/log_parts.hpp).
using tp::FindLogParts;
using tp::LogPartPath;
using tp::LogParts;

struct SessionPaths {
  std::string dir;        // the session folder
  std::string log;        // the event log (its first part)
  LogParts logs;          // every part of the event log, in order
  std::string manifest;   // dir/manifest.yaml (may not exist, e.g. for a bare lcm-logger file)
};

// SESSION is a session folder (with log.lcm and its parts, or exactly one *.lcm file) or a log
// file path (that file alone). Throws std::runtime_error naming what was looked for.
SessionPaths ResolveSession(const std::string& session);

// Whole-name channel match with an ECMAScript regex (LCM subscriptions also match whole names);
// results are cached per channel name.
class ChannelFilter {
 public:
  // Throws std::runtime_error on a bad regex.
  explicit ChannelFilter(const std::string& regex = ".*");
  bool Matches(const std::string& channel);
  const std::string& regex() const { return text_; }

 private:
  std::string text_;
  std::regex regex_;
  std::map<std::string, bool, std::less<>> cache_;
};

struct EventView {
  int64_t eventnum = 0;
  int64_t timestamp = 0;     // receive time [us since Unix epoch]
  const std::string* channel = nullptr;
  const uint8_t* data = nullptr;
  int32_t size = 0;
};

struct ReadSummary {
  int64_t events = 0;          // complete events read
  int64_t file_bytes = 0;      // size of the file
  int64_t complete_bytes = 0;  // bytes of the complete events read (headers included)
  bool stopped = false;        // the callback asked to stop
  // Bytes that are not part of a complete event: an incomplete last event (a recorder killed
  // mid-write, a file cut short) or corruption the reader skipped.
  int64_t trailing_bytes() const { return stopped ? 0 : file_bytes - complete_bytes; }
};

// Calls fn for every complete event in file order until it returns false. A truncated or
// corrupt tail ends the reading cleanly (see ReadSummary::trailing_bytes). Throws
// std::runtime_error when the file cannot be opened.
ReadSummary ForEachEvent(const std::string& log_path, const std::function<bool(const EventView&)>& fn);
// The same over every part in order; the summary adds up the parts (a torn tail of a part that
// is not the last one counts in trailing_bytes too).
ReadSummary ForEachEvent(const LogParts& parts, const std::function<bool(const EventView&)>& fn);

}  // namespace tp::log
