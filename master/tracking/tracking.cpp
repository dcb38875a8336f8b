#include "master/tracking/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/config/eigen_config.hpp"
#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

// A frame counter that went back by more than this is a tracker restart, not a reordered datagram.
constexpr uint64_t kRestartFrames = 600;
// Shortest plausible time between two tracker frames [s] (240 Hz trackers exist).
constexpr double kMinFramePeriodS = 1.0 / 240.0;

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

const char* RoleName(TrackedRole role) {
  switch (role) {
    case TrackedRole::kOperatorTorso: return "operator_torso";
    case TrackedRole::kOperatorHead: return "operator_head";
    case TrackedRole::kPlatform: return "platform";
    case TrackedRole::kOther: return "other";
  }
  return "other";
}

int64_t TrackingCounters::RejectedDatagrams() const {
  int64_t n = 0;
  for (int i = 1; i < dtrack::kNumErrors; ++i) n += rejected[i];
  return n;
}

int64_t TrackingCounters::RejectedTotal() const {
  return RejectedDatagrams() + reordered + unknown_ids + jumps;
}

TrackingConfig LoadTrackingConfig(const ConfigNode& root) {
  TrackingConfig c;
  const ConfigNode udp = root.Child("udp");
  c.port = udp.Get("port", c.port, Range{1, 65535});
  c.bind_address = udp.Get("bind_address", c.bind_address);
  c.multicast_group = udp.Get("multicast_group", c.multicast_group);
  c.multicast_interface = udp.Get("multicast_interface", c.multicast_interface);
  c.output_rate_hz = root.Get("output_rate_hz", c.output_rate_hz, Range{1, 1000});
  c.stale_limit_s = root.Get("stale_limit_s", c.stale_limit_s, Range{0.005, 10});
  c.X_WT = ReadPose(root, "X_WT", c.X_WT);

  if (root.Has("bodies")) {
    std::set<int> ids;
    std::set<std::string> roles;
    for (const ConfigNode& b : root.Children("bodies")) {
      TrackedBodyConfig body;
      body.id = b.Require<int>("id", Range{0, dtrack::kMaxBodyId});
      const std::string role =
          b.GetChoice("role", "other", {"operator_torso", "operator_head", "platform", "other"});
      body.role = role == "operator_torso"  ? TrackedRole::kOperatorTorso
                  : role == "operator_head" ? TrackedRole::kOperatorHead
                  : role == "platform"      ? TrackedRole::kPlatform
                                            : TrackedRole::kOther;
      body.X_RB = ReadPose(b, "X_RB");
      if (!ids.insert(body.id).second) b.Fail("id", "body id " + std::to_string(body.id) +
                                                       " is listed twice; give each body one entry");
      if (body.role != TrackedRole::kOther && !roles.insert(role).second) {
        b.Fail("role", "role '" + role + "' is given to two bodies; each role has one body");
      }
      c.bodies.push_back(body);
    }
  } else {
    c.bodies = {{0, TrackedRole::kOperatorTorso, Eigen::Isometry3d::Identity()},
                {1, TrackedRole::kOperatorHead, Eigen::Isometry3d::Identity()},
                {2, TrackedRole::kPlatform, Eigen::Isometry3d::Identity()}};
  }

  const ConfigNode out = root.Child("outliers");
  c.max_speed_mps = out.Get("max_speed_mps", c.max_speed_mps, Range{0.1, 100});
  c.max_angular_speed_radps =
      out.Get("max_angular_speed_radps", c.max_angular_speed_radps, Range{0.1, 1000});
  c.noise_floor_m = out.Get("noise_floor_m", c.noise_floor_m, Range{0, 1});
  c.noise_floor_rad = out.Get("noise_floor_rad", c.noise_floor_rad, Range{0, 1});
  c.reacquire_after = out.Get("reacquire_after", c.reacquire_after, Range{1, 1000});
  c.velocity_time_constant_s =
      root.Get("velocity.time_constant_s", c.velocity_time_constant_s, Range{0, 10});

  const ConfigNode model = root.Child("body_model");
  const auto l = model.GetList("p_OSl_O", {c.p_OSl_O.x(), c.p_OSl_O.y(), c.p_OSl_O.z()}, 3,
                               Range{-2, 2});
  const auto r = model.GetList("p_OSr_O", {c.p_OSr_O.x(), c.p_OSr_O.y(), c.p_OSr_O.z()}, 3,
                               Range{-2, 2});
  c.p_OSl_O = Eigen::Vector3d(l[0], l[1], l[2]);
  c.p_OSr_O = Eigen::Vector3d(r[0], r[1], r[2]);

  c.loop.period_s = 1.0 / c.output_rate_hz;
  return c;
}

TrackingReceiver::TrackingReceiver(TrackingConfig config, double start_s)
    : config_(std::move(config)), start_s_(start_s), estimates_(config_.bodies.size()) {
  for (size_t i = 0; i < config_.bodies.size(); ++i) {
    const int r = static_cast<int>(config_.bodies[i].role);
    if (r < 3) role_index_[r] = static_cast<int>(i);
  }
}

const TrackingReceiver::Estimate* TrackingReceiver::Find(TrackedRole role) const {
  const int r = static_cast<int>(role);
  if (r >= 3 || role_index_[r] < 0) return nullptr;
  return &estimates_[role_index_[r]];
}

double TrackingReceiver::Age(const Estimate& e, double now_s) const {
  return std::max(0.0, now_s - (e.seen ? e.receive_time_s : start_s_));
}

dtrack::Error TrackingReceiver::OnDatagram(const char* data, size_t size, double now_s) {
  const dtrack::Error err = dtrack::Parse(data, size, &frame_);
  if (err != dtrack::Error::kNone) {
    ++counters_.rejected[static_cast<int>(err)];
    return err;
  }
  if (has_frame_ && frame_.frame <= last_frame_ && last_frame_ - frame_.frame < kRestartFrames) {
    ++counters_.reordered;
    return dtrack::Error::kNone;
  }
  // Tracker time, unwrapped at midnight; without a timestamp the receive time stands in.
  double sample_time = now_s;
  if (frame_.has_timestamp) {
    double ts = frame_.timestamp_s;
    if (has_timestamp_) ts += 86400.0 * std::round((last_tracker_time_s_ - ts) / 86400.0);
    sample_time = ts;
    last_tracker_time_s_ = ts;
    has_timestamp_ = true;
  }
  if (has_frame_ && frame_.frame > last_frame_ + 1 && frame_.frame - last_frame_ < kRestartFrames) {
    counters_.lost_frames += static_cast<int64_t>(frame_.frame - last_frame_ - 1);
  }
  has_frame_ = true;
  last_frame_ = frame_.frame;
  last_datagram_s_ = now_s;
  ++counters_.datagrams;

  for (int i = 0; i < frame_.num_bodies; ++i) {
    const dtrack::Body& body = frame_.bodies[i];
    int index = -1;
    for (size_t k = 0; k < config_.bodies.size(); ++k) {
      if (config_.bodies[k].id == body.id) {
        index = static_cast<int>(k);
        break;
      }
    }
    if (index < 0) {
      ++counters_.unknown_ids;
      continue;
    }
    if (!body.tracked) {
      ++counters_.not_tracked;
      continue;
    }
    Apply(body, index, frame_.has_timestamp ? sample_time : now_s, now_s);
  }
  return dtrack::Error::kNone;
}

void TrackingReceiver::Apply(const dtrack::Body& body, int index, double sample_time_s,
                             double now_s) {
  Estimate& e = estimates_[index];
  Eigen::Isometry3d X_TB = Eigen::Isometry3d::Identity();
  X_TB.linear() = Eigen::Quaterniond(body.R_TB).normalized().toRotationMatrix();
  X_TB.translation() = body.p_TB_mm * 1e-3;
  const Eigen::Isometry3d X_WR = config_.X_WT * X_TB * config_.bodies[index].X_RB.inverse();

  const bool had_fresh = e.seen && !Stale(e, now_s);
  // Without tracker timestamps two datagrams drained together share a receive time; the jump test
  // then assumes the fastest plausible tracker rate.
  const double dt = sample_time_s - e.sample_time_s;
  if (e.seen) {
    const double dt_jump = std::max(dt, kMinFramePeriodS);
    const double dist = (X_WR.translation() - e.X_WR.translation()).norm();
    const double turn = AngleBetween(e.X_WR.linear(), X_WR.linear());
    const bool jump = dist > config_.max_speed_mps * dt_jump + config_.noise_floor_m ||
                      turn > config_.max_angular_speed_radps * dt_jump + config_.noise_floor_rad;
    if (jump) {
      if (++e.rejections_in_row < config_.reacquire_after) {
        ++counters_.jumps;
        return;
      }
      ++counters_.reacquired;
      e.seen = false;  // start over at the new place
    }
  }

  if (e.seen && had_fresh && dt > kMinFramePeriodS * 0.5) {
    const Eigen::Vector3d v_raw = (X_WR.translation() - e.X_WR.translation()) / dt;
    const double yaw_rate_raw = WrapAngle(Yaw(X_WR.linear()) - Yaw(e.X_WR.linear())) / dt;
    const double a = dt / (config_.velocity_time_constant_s + dt);
    e.v_W += a * (v_raw - e.v_W);
    e.yaw_rate += a * (yaw_rate_raw - e.yaw_rate);
  } else if (!(e.seen && had_fresh)) {
    e.v_W.setZero();
    e.yaw_rate = 0.0;
  }
  e.seen = true;
  e.rejections_in_row = 0;
  e.receive_time_s = now_s;
  e.sample_time_s = sample_time_s;
  e.X_WR = X_WR;
  e.quality = body.quality;
  ++counters_.measurements;
}

int32_t TrackingReceiver::UpdateStale(double now_s) {
  int32_t flags = 0;
  for (size_t i = 0; i < estimates_.size(); ++i) {
    Estimate& e = estimates_[i];
    const bool fresh = !Stale(e, now_s);
    if (e.was_fresh && !fresh) ++stale_events_;
    e.was_fresh = fresh;
    if (!fresh) {
      switch (config_.bodies[i].role) {
        case TrackedRole::kOperatorTorso: flags |= kTrackingFlagTorsoStale; break;
        case TrackedRole::kOperatorHead: flags |= kTrackingFlagHeadStale; break;
        case TrackedRole::kPlatform: flags |= kTrackingFlagPlatformStale; break;
        case TrackedRole::kOther: break;
      }
    }
  }
  const bool datagrams_fresh = now_s - last_datagram_s_ <= config_.stale_limit_s;
  if (datagrams_fresh_ && !datagrams_fresh) ++stale_events_;
  datagrams_fresh_ = datagrams_fresh;
  if (!datagrams_fresh) flags |= kTrackingFlagNoDatagrams;
  // Roles that have no configured body are always stale.
  if (role_index_[0] < 0) flags |= kTrackingFlagTorsoStale;
  if (role_index_[1] < 0) flags |= kTrackingFlagHeadStale;
  if (role_index_[2] < 0) flags |= kTrackingFlagPlatformStale;
  return flags;
}

void TrackingReceiver::FillOperator(double now_s, tracking_operator_t* m) const {
  const Estimate* torso = Find(TrackedRole::kOperatorTorso);
  const Estimate* head = Find(TrackedRole::kOperatorHead);
  static const Estimate kNever;
  const Estimate& t = torso ? *torso : kNever;
  const bool stale = !torso || Stale(t, now_s);
  const Eigen::Isometry3d& X_WO = t.X_WR;
  const Eigen::Vector3d p = X_WO.translation();
  const Eigen::Vector3d v = stale ? Eigen::Vector3d::Zero() : t.v_W;
  const Eigen::Vector3d sl = X_WO * config_.p_OSl_O;
  const Eigen::Vector3d sr = X_WO * config_.p_OSr_O;
  for (int k = 0; k < 3; ++k) {
    m->p_WT[k] = p[k];
    m->v_WT[k] = v[k];
    m->p_WSl[k] = sl[k];
    m->p_WSr[k] = sr[k];
  }
  ToWxyz(Eigen::Quaterniond(X_WO.linear()), m->quat_WT);
  m->yaw = Yaw(X_WO.linear());
  m->head_valid = head && head->seen && !Stale(*head, now_s);
  const Eigen::Vector3d ph = head ? Eigen::Vector3d(head->X_WR.translation()) : Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) m->p_WHead[k] = ph[k];
  m->age_s = Age(t, now_s);
  m->stale = stale;
}

void TrackingReceiver::FillPlatform(double now_s, tracking_platform_t* m) const {
  const Estimate* platform = Find(TrackedRole::kPlatform);
  static const Estimate kNever;
  const Estimate& e = platform ? *platform : kNever;
  const bool stale = !platform || Stale(e, now_s);
  m->x = e.X_WR.translation().x();
  m->y = e.X_WR.translation().y();
  m->psi = Yaw(e.X_WR.linear());
  m->vx = stale ? 0.0 : e.v_W.x();
  m->vy = stale ? 0.0 : e.v_W.y();
  m->psi_dot = stale ? 0.0 : e.yaw_rate;
  m->age_s = Age(e, now_s);
  m->stale = stale;
}

void TrackingReceiver::FillBodies(double now_s, tracking_bodies_t* m) const {
  const int n = static_cast<int>(config_.bodies.size());
  if (m->num_bodies != n || static_cast<int>(m->bodies.size()) != n) {
    m->bodies.resize(n);  // first call only
    m->num_bodies = n;
  }
  m->frame = static_cast<int64_t>(last_frame_);
  m->tracker_time_s = std::fmod(last_tracker_time_s_, 86400.0);
  for (int i = 0; i < n; ++i) {
    const Estimate& e = estimates_[i];
    tracking_body_t& b = m->bodies[i];
    const bool stale = Stale(e, now_s);
    b.id = config_.bodies[i].id;
    b.role = RoleName(config_.bodies[i].role);
    b.quality = e.seen ? e.quality : 0.0;
    const Eigen::Vector3d p = e.X_WR.translation();
    const Eigen::Vector3d v = stale ? Eigen::Vector3d::Zero() : e.v_W;
    for (int k = 0; k < 3; ++k) {
      b.p_WB[k] = p[k];
      b.v_WB[k] = v[k];
    }
    ToWxyz(Eigen::Quaterniond(e.X_WR.linear()), b.quat_WB);
    b.age_s = Age(e, now_s);
    b.stale = stale;
  }
}

}  // namespace tp
