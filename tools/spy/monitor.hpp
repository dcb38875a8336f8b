#pragma once
// tp-spy's model: per-channel traffic statistics over a sliding window, fed with (channel, bytes,
// receive time). Pure (no I/O, no clock): the caller passes times, so tests drive it directly.
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/lcmreflect/schema.hpp"
#include "common/lcmreflect/stream.hpp"

namespace tp::spy {

struct ChannelRow {
  std::string channel;
  std::string type;            // "tp.haptic_state_t", or "unknown"
  uint64_t fingerprint = 0;    // of the latest message (0 when shorter than 8 bytes)
  bool known = false;          // fingerprint found in the registry
  int64_t count = 0;           // messages since the start
  double rate_hz = 0;          // over the window (see TrafficMonitor)
  double period_mean_s = 0;    // mean time between messages in the window
  double jitter_s = 0;         // standard deviation of the time between messages in the window
  double period_max_s = 0;     // longest time between messages in the window
  double bandwidth_Bps = 0;    // payload bytes per second over the window
  int64_t lost = 0;            // messages missing according to seq gaps per publisher, since the start
  int64_t publishers = 0;      // publishers told apart by their process/source field (1 without)
  int64_t reordered = 0;       // seq went backwards (publisher restart or reordering)
  int64_t errors = 0;          // known fingerprint but the payload does not decode
  double age_s = 0;            // time since the latest message
  int64_t size_bytes = 0;      // size of the latest message
};

enum class SortKey { kChannel, kType, kRate, kJitter, kBandwidth, kLost, kAge, kCount };

// Parses "channel", "type", "rate", "jitter", "bw", "lost", "age", "count"; nullopt otherwise.
std::optional<SortKey> ParseSortKey(std::string_view name);
const char* SortKeyName(SortKey key);
// Sorts rows by key; numbers largest first and names A-Z unless `reverse`.
void SortRows(std::vector<ChannelRow>* rows, SortKey key, bool reverse);

class TrafficMonitor {
 public:
  // window_s > 0: how far back rates, jitter and bandwidth look.
  TrafficMonitor(const lcmreflect::TypeRegistry& types, double window_s);

  // Records one message received at monotonic time t_s (non-decreasing per channel).
  void Add(std::string_view channel, const void* data, size_t size, double t_s);

  // One row per channel seen, in channel order. Rate over the window is (n - 1) / (t_last - t_first)
  // for the n messages in the window plus the last one before it (exact for periodic publishers,
  // works for channels slower than the window); once a channel goes quiet for longer than its mean
  // period the span is stretched to `now_s` so the rate decays instead of freezing.
  std::vector<ChannelRow> Snapshot(double now_s) const;

  struct Latest {
    std::vector<uint8_t> bytes;
    double receive_time_s = 0;
  };
  // The latest message of a channel; nullptr when none arrived.
  const Latest* LatestOf(const std::string& channel) const;
  double window_s() const { return window_s_; }

 private:
  struct Sample {
    double t_s;
    int64_t size;
  };
  struct Channel {
    std::deque<Sample> samples;   // in the window, plus the newest one before it
    Latest latest;
    lcmreflect::StreamTracker stream;
    int64_t count = 0;
  };
  size_t FirstInWindow(const Channel& c, double now_s) const;

  const lcmreflect::TypeRegistry* types_;
  double window_s_;
  std::map<std::string, Channel, std::less<>> channels_;
};

struct TableOptions {
  SortKey sort = SortKey::kChannel;
  bool reverse = false;
  int width = 0;        // clip lines to this many columns (0: no clipping)
};

// The table as text lines (header first), columns explained in tools/README.md.
std::vector<std::string> TableLines(const std::vector<ChannelRow>& rows, const TableOptions& options);

// {"lcm_url":..., "window_s":..., "elapsed_s":..., "channels":[{...}, ...]}
std::string SnapshotJson(const std::vector<ChannelRow>& rows, const std::string& lcm_url,
                         double window_s, double elapsed_s);

// The latest message of `channel` decoded, as text lines (header first) or JSON.
std::vector<std::string> DecodeLines(const TrafficMonitor& monitor,
                                     const lcmreflect::TypeRegistry& types,
                                     const std::string& channel, double now_s);
std::string DecodeJson(const TrafficMonitor& monitor, const lcmreflect::TypeRegistry& types,
                       const std::string& channel, double now_s);

}  // namespace tp::spy
