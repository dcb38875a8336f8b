#pragma once
// The simulated tracking system: at its frame rate it measures the torso, head and platform targets
// in the tracker frame T (true pose + white noise, positions quantised to the resolution, occasional
// drop-outs and occlusions) and writes an ART DTrack datagram (common/tracking/dtrack.hpp).
// Deterministic for a given seed; MakeDatagram does not allocate.
#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "common/tracking/dtrack.hpp"

namespace tp {

struct TrackerSimConfig {
  double rate_hz = 60.0;                 // DTrack frame rate
  std::string host = "127.0.0.1";        // where tp-tracking listens (unicast or a multicast group)
  int port = 5000;
  int multicast_ttl = 0;
  // The tracker frame in W: must match tp-tracking's X_WT (config/tracking.yaml).
  Eigen::Isometry3d X_WT = Eigen::Translation3d(-2.5, -2.5, 0.0) * Eigen::Isometry3d::Identity();
  double resolution_m = 0.001;           // positions are quantised to this (Sec. 5.1: about 1 mm)
  double position_noise_m = 0.0003;      // white noise before quantisation, 1 sigma per axis
  double angle_noise_rad = 0.001;        // orientation noise, 1 sigma per axis
  double dropout_probability = 0.01;     // a body is missing from a frame with this probability
  double occlusion_rate_hz = 0.05;       // occlusions per body and second ...
  double occlusion_duration_s = 0.15;    // ... each lasting this long
  bool report_untracked = false;         // list missing bodies with quality -1 instead of omitting
  int torso_id = 0, head_id = 1, platform_id = 2;  // DTrack body ids (as tp-tracking's `bodies`)
  Eigen::Isometry3d X_PB = Eigen::Isometry3d::Identity();  // platform target in P (tp-tracking X_RB)
};

// Reads the `tracker` section (keys as the members; X_WT and X_PB as {xyz, rpy_deg}; the ids under
// `ids: {operator_torso, operator_head, platform}`). Throws ConfigError.
TrackerSimConfig LoadTrackerSimConfig(const ConfigNode& node);

class TrackerSim {
 public:
  // midnight_offset_s: seconds since midnight at sim time 0 (the `ts` of the first frame).
  TrackerSim(const TrackerSimConfig& config, uint32_t seed, double midnight_offset_s);

  // True when a frame is due at sim time t (then MakeDatagram must be called).
  bool Due(double t) const { return t + 1e-9 >= next_frame_t_; }
  // Measures the true poses (torso target O, head, platform P, all in W) and writes the datagram
  // into buffer. Returns its length (0 if it does not fit). Advances the frame schedule.
  size_t MakeDatagram(double t, const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_WHd,
                      const Eigen::Isometry3d& X_WP, char* buffer, size_t capacity);

  uint64_t frames() const { return frame_; }
  int64_t dropped_bodies() const { return dropped_; }
  bool last_frame_complete() const { return last_complete_; }
  const dtrack::Frame& last_frame() const { return frame_msg_; }
  const TrackerSimConfig& config() const { return config_; }

 private:
  bool Visible(int body, double t);
  void Measure(int id, const Eigen::Isometry3d& X_WB, dtrack::Body* out);

  TrackerSimConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  double midnight_offset_s_;
  double next_frame_t_ = 0;
  uint64_t frame_ = 0;
  int64_t dropped_ = 0;
  double occluded_until_[3] = {-1, -1, -1};
  bool last_complete_ = true;
  dtrack::Frame frame_msg_;
};

}  // namespace tp
