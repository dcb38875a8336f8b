#pragma once
// `tp-log replay`: plays a log back with its original timing (scaled by --speed).
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "tools/log/log_io.hpp"

namespace tp::log {

struct ReplayOptions {
  double speed = 1.0;        // > 0; 2 plays twice as fast
  std::string channels = ".*";
  double start_s = 0;        // skip events before log start + start_s
  double end_s = std::numeric_limits<double>::infinity();  // stop after log start + end_s
  bool loop = false;
  bool with_estop = false;   // also replay the engaging TP_ESTOP messages (off by default: a
                             // replayed e-stop acts on whatever live stack shares the bus);
                             // released states are never replayed
};

// What a replay will play (one pass over the log, before playing).
struct ReplayPlan {
  int64_t log_first_utime = 0;   // the log's first event (what --start/--end count from)
  int64_t first_utime = 0;       // first selected event
  int64_t last_utime = 0;        // last selected event
  int64_t events = 0;            // selected events per pass
  double duration_s() const { return 1e-6 * static_cast<double>(last_utime - first_utime); }
};

// Throws std::runtime_error when the log cannot be read or the regex is bad.
ReplayPlan PlanReplay(const LogParts& log, const ReplayOptions& options);

// Progress of one pass, for the caller's progress bar.
struct ReplayProgress {
  double played_s = 0;       // log time of the latest published event, from the first selected
  int64_t events = 0;        // published in this pass
  int pass = 1;
};

// Plays the plan's events once: waits until each is due, then publishes it. `wait_until(t_s)`
// blocks until pass_start_s + (event time - first) / speed (seconds on the caller's clock; the
// caller passes its clock's time at the start as pass_start_s) and returns false to abort.
// `publish` returns false on a transport error (counted, playback goes on). Returns false when
// aborted.
bool PlayOnce(const LogParts& log, const ReplayOptions& options, const ReplayPlan& plan,
              double pass_start_s, const std::function<bool(double due_s)>& wait_until,
              const std::function<bool(const EventView&)>& publish, ReplayProgress* progress,
              int64_t* publish_errors);

}  // namespace tp::log
