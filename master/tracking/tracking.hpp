#pragma once
// The tracking receiver: ART DTrack datagrams in the tracker frame T -> poses and velocities of the
// operator's torso and head and of the platform in the room frame W.
//
// Frames: T tracker, W room, B a tracked target (body), R the frame of the body's role: O the
// operator's torso (x forward, y to the operator's left, z up; called "T" in tracking_operator_t),
// Hd the head, P the platform. X_WR = X_WT * X_TB * X_RB^-1, with X_RB configured per body.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "common/runtime/loop.hpp"
#include "common/tracking/dtrack.hpp"
#include "tp/tracking_bodies_t.hpp"
#include "tp/tracking_operator_t.hpp"
#include "tp/tracking_platform_t.hpp"

namespace tp {

enum class TrackedRole : int8_t { kOperatorTorso = 0, kOperatorHead, kPlatform, kOther };
// "operator_torso", "operator_head", "platform", "other".
const char* RoleName(TrackedRole role);

struct TrackedBodyConfig {
  int id = 0;                                               // DTrack body id (0-based, as sent)
  TrackedRole role = TrackedRole::kOther;
  Eigen::Isometry3d X_RB = Eigen::Isometry3d::Identity();  // the target B in its role frame R
};

struct TrackingConfig {
  // UDP input.
  std::string bind_address = "0.0.0.0";
  int port = 5000;
  std::string multicast_group;                  // empty: unicast
  std::string multicast_interface = "0.0.0.0";
  // Output.
  double output_rate_hz = 100.0;
  double stale_limit_s = 0.2;                   // a body older than this is flagged stale
  // Tracker frame in the room: default origin in the room's south-west floor corner.
  Eigen::Isometry3d X_WT = Eigen::Translation3d(-2.5, -2.5, 0.0) * Eigen::Isometry3d::Identity();
  std::vector<TrackedBodyConfig> bodies;        // default: torso 0, head 1, platform 2
  // Outlier rejection: a measurement that moved farther than max_speed * dt + noise_floor (or
  // turned faster than max_angular_speed) since the last accepted one is rejected; after
  // `reacquire_after` rejections in a row the body is re-acquired at its new place.
  double max_speed_mps = 3.0;
  double max_angular_speed_radps = 12.0;
  double noise_floor_m = 0.01;
  double noise_floor_rad = 0.05;
  int reacquire_after = 5;
  double velocity_time_constant_s = 0.05;       // first-order filter on finite differences
  // Body model: shoulders in the torso frame O.
  Eigen::Vector3d p_OSl_O{0.0, 0.19, 0.15};
  Eigen::Vector3d p_OSr_O{0.0, -0.19, 0.15};
  LoopConfig loop;                              // period from output_rate_hz
};

// Reads a tracking configuration (see config/tracking.yaml); throws ConfigError naming the key.
// Does not call CheckAllKeysUsed (the caller does, after reading everything it owns).
TrackingConfig LoadTrackingConfig(const ConfigNode& root);

// What the receiver counts. Rejections are by reason; none of them is fatal.
struct TrackingCounters {
  int64_t datagrams = 0;                              // accepted datagrams
  std::array<int64_t, dtrack::kNumErrors> rejected{};  // rejected datagrams by parse error
  int64_t reordered = 0;      // datagram whose frame counter is not newer than the last one
  int64_t unknown_ids = 0;    // bodies whose id is not configured
  int64_t jumps = 0;          // measurements rejected as outliers (too fast)
  int64_t reacquired = 0;     // bodies re-acquired after a run of rejected jumps
  int64_t not_tracked = 0;    // bodies reported with quality < 0 (not a rejection)
  int64_t measurements = 0;   // accepted body measurements
  int64_t socket_errors = 0;  // receive errors
  int64_t lost_frames = 0;    // tracker frames missing according to the frame counter
  int64_t RejectedDatagrams() const;
  // Everything rejected: datagrams, reordered datagrams, unknown ids and jumps.
  int64_t RejectedTotal() const;
};

// Flag bits in the heartbeat of tp-tracking.
inline constexpr int32_t kTrackingFlagTorsoStale = 1;
inline constexpr int32_t kTrackingFlagHeadStale = 2;
inline constexpr int32_t kTrackingFlagPlatformStale = 4;
inline constexpr int32_t kTrackingFlagNoDatagrams = 8;

// Pure receiver logic (no sockets, no bus): feed datagrams, read the estimates. Not thread-safe.
// OnDatagram and the Fill functions do not allocate once FillBodies has sized its message.
class TrackingReceiver {
 public:
  // start_s: monotonic time of start; a body never seen reports its age as now - start_s.
  TrackingReceiver(TrackingConfig config, double start_s);

  // Parses and applies one datagram received at monotonic time now_s. Returns the parse result.
  dtrack::Error OnDatagram(const char* data, size_t size, double now_s);
  // Counts a datagram that could not be handed over (too long for the receive buffer).
  void CountOversized() { ++counters_.rejected[static_cast<int>(dtrack::Error::kOversized)]; }
  void CountSocketError() { ++counters_.socket_errors; }

  void FillOperator(double now_s, tracking_operator_t* msg) const;
  void FillPlatform(double now_s, tracking_platform_t* msg) const;
  void FillBodies(double now_s, tracking_bodies_t* msg) const;
  // Updates the stale watches (call once per output cycle); returns the kTrackingFlag* bits.
  int32_t UpdateStale(double now_s);

  const TrackingCounters& counters() const { return counters_; }
  int64_t stale_events() const { return stale_events_; }
  const TrackingConfig& config() const { return config_; }

  // The estimate of one configured body.
  struct Estimate {
    bool seen = false;
    double receive_time_s = 0;   // monotonic time of the last accepted measurement
    double sample_time_s = 0;    // tracker time (or receive time) of that measurement
    Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();  // the role frame R in W
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   // linear velocity in W [m/s]
    double yaw_rate = 0;                             // [rad/s]
    double quality = 0;
    int rejections_in_row = 0;
    bool was_fresh = false;      // for stale-event counting
  };
  // nullptr if no body has this role.
  const Estimate* Find(TrackedRole role) const;
  double Age(const Estimate& e, double now_s) const;
  // Never seen is stale (nothing to report yet), as is a body not seen within stale_limit_s.
  bool Stale(const Estimate& e, double now_s) const { return !e.seen || Age(e, now_s) > config_.stale_limit_s; }

 private:
  void Apply(const dtrack::Body& body, int index, double sample_time_s, double now_s);

  TrackingConfig config_;
  double start_s_;
  std::vector<Estimate> estimates_;            // parallel to config_.bodies
  std::array<int, 3> role_index_{{-1, -1, -1}};  // torso, head, platform -> index
  dtrack::Frame frame_;                        // scratch for the parser
  bool has_frame_ = false;
  bool has_timestamp_ = false;
  uint64_t last_frame_ = 0;
  double last_tracker_time_s_ = 0;
  double last_datagram_s_ = -1e300;
  TrackingCounters counters_;
  int64_t stale_events_ = 0;
  bool datagrams_fresh_ = false;
};

}  // namespace tp
