#include "master/master_sim/tracker_sim.hpp"

#include <cmath>

#include "common/config/eigen_config.hpp"

namespace tp {

TrackerSimConfig LoadTrackerSimConfig(const ConfigNode& n) {
  TrackerSimConfig c;
  c.rate_hz = n.Get("rate_hz", c.rate_hz, Range{1, 1000});
  c.host = n.Get("host", c.host);
  c.port = n.Get("port", c.port, Range{1, 65535});
  c.multicast_ttl = n.Get("multicast_ttl", c.multicast_ttl, Range{0, 255});
  c.X_WT = ReadPose(n, "X_WT", c.X_WT);
  c.resolution_m = n.Get("resolution_m", c.resolution_m, Range{0, 0.1});
  c.position_noise_m = n.Get("position_noise_m", c.position_noise_m, Range{0, 0.1});
  c.angle_noise_rad = n.Get("angle_noise_rad", c.angle_noise_rad, Range{0, 0.2});
  c.dropout_probability = n.Get("dropout_probability", c.dropout_probability, Range{0, 1});
  c.occlusion_rate_hz = n.Get("occlusion_rate_hz", c.occlusion_rate_hz, Range{0, 10});
  c.occlusion_duration_s = n.Get("occlusion_duration_s", c.occlusion_duration_s, Range{0, 10});
  c.report_untracked = n.Get("report_untracked", c.report_untracked);
  const Range id{0, dtrack::kMaxBodyId};
  c.torso_id = n.Get("ids.operator_torso", c.torso_id, id);
  c.head_id = n.Get("ids.operator_head", c.head_id, id);
  c.platform_id = n.Get("ids.platform", c.platform_id, id);
  if (c.torso_id == c.head_id || c.torso_id == c.platform_id || c.head_id == c.platform_id) {
    n.Fail("ids", "the three body ids must differ");
  }
  c.X_PB = ReadPose(n, "X_PB", c.X_PB);
  return c;
}

TrackerSim::TrackerSim(const TrackerSimConfig& config, uint32_t seed, double midnight_offset_s)
    : config_(config), rng_(seed), midnight_offset_s_(midnight_offset_s) {}

bool TrackerSim::Visible(int body, double t) {
  if (t < occluded_until_[body]) return false;
  const double dt = 1.0 / config_.rate_hz;
  if (config_.occlusion_rate_hz > 0 && uniform_(rng_) < config_.occlusion_rate_hz * dt) {
    occluded_until_[body] = t + config_.occlusion_duration_s;
    return false;
  }
  return uniform_(rng_) >= config_.dropout_probability;
}

void TrackerSim::Measure(int id, const Eigen::Isometry3d& X_WB, dtrack::Body* out) {
  const Eigen::Isometry3d X_TB = config_.X_WT.inverse() * X_WB;
  Eigen::Vector3d p = X_TB.translation();
  for (int k = 0; k < 3; ++k) {
    p[k] += config_.position_noise_m * normal_(rng_);
    if (config_.resolution_m > 0) p[k] = std::round(p[k] / config_.resolution_m) * config_.resolution_m;
  }
  const Eigen::Vector3d e(normal_(rng_), normal_(rng_), normal_(rng_));
  const Eigen::Vector3d rotvec = e * config_.angle_noise_rad;
  Eigen::Matrix3d R = X_TB.linear();
  if (rotvec.norm() > 0) R = Eigen::AngleAxisd(rotvec.norm(), rotvec.normalized()) * R;
  out->id = id;
  out->tracked = true;
  out->quality = 1.0;
  out->has_angles = true;
  out->p_TB_mm = p * 1000.0;
  out->R_TB = R;
  out->angles_deg = dtrack::AnglesDegFromRotation(R);
}

size_t TrackerSim::MakeDatagram(double t, const Eigen::Isometry3d& X_WO,
                                const Eigen::Isometry3d& X_WHd, const Eigen::Isometry3d& X_WP,
                                char* buffer, size_t capacity) {
  const double period = 1.0 / config_.rate_hz;
  next_frame_t_ = std::max(next_frame_t_ + period, t + 0.5 * period);  // no burst after a stall
  ++frame_;
  dtrack::Frame& f = frame_msg_;
  f.has_frame = true;
  f.frame = frame_;
  f.has_timestamp = true;
  f.timestamp_s = std::fmod(midnight_offset_s_ + t, 86400.0);
  f.num_calibrated = 3;
  f.num_bodies = 0;
  f.skipped_lines = 0;
  const int ids[3] = {config_.torso_id, config_.head_id, config_.platform_id};
  const Eigen::Isometry3d X_WP_target = X_WP * config_.X_PB;
  const Eigen::Isometry3d* poses[3] = {&X_WO, &X_WHd, &X_WP_target};
  last_complete_ = true;
  for (int b = 0; b < 3; ++b) {
    dtrack::Body& body = f.bodies[f.num_bodies];
    if (Visible(b, t)) {
      Measure(ids[b], *poses[b], &body);
      ++f.num_bodies;
    } else {
      ++dropped_;
      last_complete_ = false;
      if (config_.report_untracked) {
        body = dtrack::Body{};
        body.id = ids[b];
        body.quality = -1.0;
        body.tracked = false;
        ++f.num_bodies;
      }
    }
  }
  return dtrack::Write(f, buffer, capacity);
}

}  // namespace tp
