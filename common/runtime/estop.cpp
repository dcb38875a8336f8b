#include "common/runtime/estop.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "common/runtime/clock.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp {
namespace {

constexpr size_t kMaxName = 64;
constexpr size_t kMaxReason = 400;  // every reason is cut to this (no allocation when assigned)
constexpr int64_t kNoBase = -1;     // Mark::instance: any released state counts (the start)
constexpr int64_t kFirstHeard = -2; // Mark::instance: the first state heard becomes the mark

std::string ValidateEstop(const estop_t& m) {
  if (m.source.empty() || m.source.size() > kMaxName) return "source empty or longer than 64";
  if (m.reason.size() > 256) return "reason longer than 256";
  if (m.kind != estop_t::STATE && m.kind != estop_t::ENGAGE) return "unknown kind";
  if (m.instance <= 0) return "instance not positive";
  if (m.release_count < 0 || m.enable_count < 0) return "negative count";
  if (!std::isfinite(m.period_s) || m.period_s < 0 || m.period_s > 10) return "period_s outside [0, 10]";
  return "";
}

}  // namespace

void ValidateEstopConfig(const EstopConfig& config) {
  if (config.stations.empty())
    throw std::invalid_argument("--estop-stations: name at least one e-stop station (e.g. operator)");
  for (const std::string& s : config.stations)
    if (s.empty() || s.size() > kMaxName)
      throw std::invalid_argument("--estop-stations: station name '" + s + "' must have 1 to 64 characters");
  if (!(config.timeout_s > 0 && config.timeout_s <= 10))
    throw std::invalid_argument("--estop-timeout-s: " + std::to_string(config.timeout_s) +
                                " is outside (0, 10] s");
}

EstopGuard::EstopGuard(Bus& bus, std::string process, EstopConfig config,
                       std::function<bool()> fault_active)
    : sub_(bus, channels::kEstop, 64, ValidateEstop, Publishers::kMany),
      pub_(bus, channels::kEstop),
      process_(std::move(process)),
      config_(std::move(config)),
      fault_active_(std::move(fault_active)),
      instance_(NowUtime()) {
  ValidateEstopConfig(config_);
  for (const std::string& name : config_.stations) {
    Station st;
    st.name = name;
    st.silent_reason = "e-stop station '" + name + "' silent for more than " +
                       fmt::format("{:g}", config_.timeout_s) + " s";
    st.engaged_reason.reserve(kMaxReason);
    stations_.push_back(std::move(st));
  }
  inbox_.reserve(64);
  reason_.reserve(kMaxReason);
  reason_ = "waiting for a released state of e-stop station '" + config_.stations.front() + "'";
}

EstopGuard::Station* EstopGuard::Find(const std::string& name) {
  for (Station& st : stations_)
    if (st.name == name) return &st;
  return nullptr;
}

bool EstopGuard::After(const Station& st, const Mark& base, int64_t count) {
  if (base.instance == kNoBase) return true;
  if (base.instance == kFirstHeard) return false;
  // A restarted station starts engaged: a released state of a new instance was released since.
  return st.instance != base.instance || count > base.count;
}

void EstopGuard::Update(double now_s) {
  inbox_.clear();
  sub_.Drain(&inbox_);
  for (const Sample<estop_t>& s : inbox_) Take(s);
  // While a configured station is engaged or silent, nothing given before counts as a release.
  for (const Station& st : stations_) {
    if (st.heard && now_s - st.last_s > config_.timeout_s) {
      Latch(st.silent_reason);
    } else if (st.heard && st.engaged) {
      Latch(st.engaged_reason);
    }
  }
  if (latched_) TryRelease(now_s);
  if (!latched_ && !enabled_) {
    for (const Station& st : stations_) {
      if (!After(st, st.enable_base, st.enable_count)) continue;
      enabled_ = true;
      ++counters_.enables;
      reason_.clear();
      spdlog::info("{}: enabled by e-stop station '{}'", process_, st.name);
      break;
    }
  }
}

void EstopGuard::Take(const Sample<estop_t>& s) {
  const estop_t& m = s.msg;
  if (m.kind == estop_t::ENGAGE) {
    ++counters_.engages;
    Latch("e-stop from " + m.source + (m.reason.empty() ? "" : ": " + m.reason));
    return;
  }
  Station* st = Find(m.source);
  if (st) {
    TakeState(st, m, s.receive_time_s);
  } else if (m.engaged) {
    ++counters_.engages;
    Latch("e-stop station '" + m.source + "' engaged" + (m.reason.empty() ? "" : ": " + m.reason));
  } else {
    ++counters_.ignored_releases;  // released states count only from the configured stations
  }
}

void EstopGuard::TakeState(Station* st, const estop_t& m, double t) {
  if (st->heard && (m.instance < st->instance || (m.instance == st->instance && m.seq <= st->seq))) {
    ++counters_.rejected;  // an older instance, or a replayed / reordered state
    return;
  }
  st->heard = true;
  st->last_s = t;
  st->instance = m.instance;
  st->seq = m.seq;
  st->engaged = m.engaged;
  st->release_count = m.release_count;
  st->enable_count = m.enable_count;
  if (m.engaged) st->engaged_reason = ("e-stop station '" + st->name + "' engaged: " + m.reason).substr(0, kMaxReason - 1);
  if (st->release_base.instance == kFirstHeard) st->release_base = Mark{m.instance, m.release_count};
  if (st->enable_base.instance == kFirstHeard) st->enable_base = Mark{m.instance, m.enable_count};
  if (m.engaged) ++counters_.engages;
}

void EstopGuard::Latch(const std::string& reason) {
  if (!latched_ || reason.compare(0, kMaxReason - 1, reason_) != 0) spdlog::warn("{}: stopped: {}", process_, reason);
  latched_ = true;
  start_wait_ = false;
  enabled_ = false;
  reason_.assign(reason, 0, kMaxReason - 1);
  for (Station& st : stations_)
    st.release_base = st.heard ? Mark{st.instance, st.release_count} : Mark{kFirstHeard, 0};
}

void EstopGuard::TryRelease(double now_s) {
  bool released = false;
  for (const Station& st : stations_) {
    if (!st.heard || st.engaged || now_s - st.last_s > config_.timeout_s) return;
    released = released || After(st, st.release_base, st.release_count);
  }
  if (!released) return;
  for (Station& st : stations_) st.release_base = Mark{st.instance, st.release_count};
  if (fault_active_ && fault_active_()) {
    ++counters_.refused_releases;
    reason_ = "e-stop release refused: a fault persists (clear it, then release again)";
    spdlog::warn("{}: {}", process_, reason_);
    return;
  }
  latched_ = false;
  ++counters_.releases;
  for (Station& st : stations_) st.enable_base = Mark{st.instance, st.enable_count};
  reason_ = "e-stop released: holding until an enable (tools/tp enable)";
  spdlog::info("{}: {}", process_, reason_);
}

void EstopGuard::Trigger(const std::string& reason) {
  Latch(process_ + ": " + reason);
  estop_t m;
  m.instance = instance_;
  m.source = process_.substr(0, kMaxName);
  m.kind = estop_t::ENGAGE;
  m.engaged = true;
  m.reason = reason.substr(0, 256);
  pub_.Publish(m);
}

void EstopGuard::RequireEnable(const std::string& reason) {
  for (Station& st : stations_)
    st.enable_base = st.heard ? Mark{st.instance, st.enable_count} : Mark{kFirstHeard, 0};
  if (!enabled_) return;
  enabled_ = false;
  reason_.assign(reason, 0, kMaxReason - 1);
  spdlog::warn("{}: holding until an enable: {}", process_, reason);
}

bool FollowEstop(const EstopGuard& guard, const std::string& reason, Lifecycle* life) {
  FollowEstop(guard.latched(), guard.enabled(), reason, life);
  return guard.enabled();
}

}  // namespace tp
