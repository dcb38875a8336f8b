#include "tools/log/replay.hpp"

#include <cmath>
#include <stdexcept>

#include "tp/estop_t.hpp"

namespace tp::log {

namespace {

// A recorded e-stop that stops things may be replayed; one that releases never is: a station's
// released state replayed onto a live bus would count as the first released state of a process
// that has just started.
bool ReleasesTheEstop(const EventView& e) {
  estop_t m;
  if (m.decode(e.data, 0, e.size) != e.size) return true;  // undecodable: not replayed either
  return !m.engaged;
}

bool Selected(const EventView& e, const ReplayOptions& o, ChannelFilter& filter,
              int64_t log_first_utime) {
  const double t = 1e-6 * static_cast<double>(e.timestamp - log_first_utime);
  if (t < o.start_s || t > o.end_s) return false;
  if (*e.channel == "TP_ESTOP" && (!o.with_estop || ReleasesTheEstop(e))) return false;
  return filter.Matches(*e.channel);
}

}  // namespace

ReplayPlan PlanReplay(const LogParts& log, const ReplayOptions& o) {
  if (!(o.speed > 0 && std::isfinite(o.speed))) throw std::runtime_error("--speed must be > 0");
  if (o.end_s < o.start_s) throw std::runtime_error("--end must not be before --start");
  ChannelFilter filter(o.channels);
  ReplayPlan plan;
  bool first = true;
  ForEachEvent(log, [&](const EventView& e) {
    if (first) {
      plan.log_first_utime = e.timestamp;
      first = false;
    }
    if (!Selected(e, o, filter, plan.log_first_utime)) return true;
    if (plan.events == 0) plan.first_utime = e.timestamp;
    plan.last_utime = e.timestamp;
    ++plan.events;
    return true;
  });
  return plan;
}

bool PlayOnce(const LogParts& log, const ReplayOptions& o, const ReplayPlan& plan,
              double pass_start_s, const std::function<bool(double)>& wait_until,
              const std::function<bool(const EventView&)>& publish, ReplayProgress* progress,
              int64_t* publish_errors) {
  ChannelFilter filter(o.channels);
  bool aborted = false;
  progress->events = 0;
  progress->played_s = 0;
  ForEachEvent(log, [&](const EventView& e) {
    if (!Selected(e, o, filter, plan.log_first_utime)) return true;
    // Events are in receive order; a timestamp that goes backwards plays at once.
    const double log_s = 1e-6 * static_cast<double>(e.timestamp - plan.first_utime);
    if (!wait_until(pass_start_s + log_s / o.speed)) {
      aborted = true;
      return false;
    }
    if (!publish(e) && publish_errors) ++*publish_errors;
    ++progress->events;
    progress->played_s = log_s;
    return progress->events < plan.events;  // the log may have grown since the plan
  });
  return !aborted;
}

}  // namespace tp::log
