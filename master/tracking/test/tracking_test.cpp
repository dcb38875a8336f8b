#include "master/tracking/tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "common/geometry/geometry.hpp"
#include "master/tracking/tracking_node.hpp"

namespace tp {
namespace {

using dtrack::Body;
using dtrack::Frame;

struct Pose {
  int id;
  Eigen::Vector3d p_T_m;  // position in T [m]
  double yaw_T = 0;       // rotation about z_T [rad]
};

// Writes one datagram with the given bodies (positions in metres, converted to DTrack's mm).
std::string Datagram(uint64_t frame, double ts, std::initializer_list<Pose> poses,
                     bool with_timestamp = true) {
  Frame f;
  f.frame = frame;
  f.has_timestamp = with_timestamp;
  f.timestamp_s = ts;
  f.num_calibrated = 3;
  for (const Pose& p : poses) {
    Body& b = f.bodies[f.num_bodies++];
    b.id = p.id;
    b.tracked = true;
    b.quality = 1.0;
    b.has_angles = true;
    b.p_TB_mm = p.p_T_m * 1000.0;
    b.R_TB = Eigen::AngleAxisd(p.yaw_T, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.angles_deg = dtrack::AnglesDegFromRotation(b.R_TB);
  }
  char buf[dtrack::kMaxDatagramBytes];
  const size_t n = dtrack::Write(f, buf, sizeof(buf));
  return std::string(buf, n);
}

TrackingConfig DefaultConfig() { return LoadTrackingConfig(ConfigNode::Empty()); }

TEST(TrackingReceiver, TransformsTrackerPosesIntoTheRoomAndPlacesTheShoulders) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  // Default X_WT: T's origin at the room's south-west corner (-2.5, -2.5, 0) in W, axes parallel.
  const std::string d = Datagram(1, 100.0, {{0, {2.5, 2.5, 1.3}, M_PI / 2}});
  ASSERT_EQ(rx.OnDatagram(d.data(), d.size(), 10.0), dtrack::Error::kNone);
  tracking_operator_t op{};
  rx.FillOperator(10.01, &op);
  EXPECT_NEAR(op.p_WT[0], 0.0, 1e-6);
  EXPECT_NEAR(op.p_WT[1], 0.0, 1e-6);
  EXPECT_NEAR(op.p_WT[2], 1.3, 1e-6);
  EXPECT_NEAR(op.yaw, M_PI / 2, 1e-6);
  // Facing +y in W: the left shoulder (y_O = +0.19) lies at -x in W, 0.15 m above the torso target.
  EXPECT_NEAR(op.p_WSl[0], -0.19, 1e-6);
  EXPECT_NEAR(op.p_WSl[1], 0.0, 1e-6);
  EXPECT_NEAR(op.p_WSl[2], 1.45, 1e-6);
  EXPECT_NEAR(op.p_WSr[0], 0.19, 1e-6);
  EXPECT_FALSE(op.stale);
  EXPECT_NEAR(op.age_s, 0.01, 1e-9);
  EXPECT_FALSE(op.head_valid);  // head (id 1) not in the datagram
}

TEST(TrackingReceiver, AppliesTheConfiguredTrackerPoseAndTargetOffset) {
  const ConfigNode root = ConfigNode::LoadString(R"(
X_WT: {xyz: [1.0, 0.0, 0.0], rpy_deg: [0, 0, 180]}
bodies:
  - {id: 4, role: platform, X_RB: {xyz: [0.1, 0.0, 1.2]}}
)");
  TrackingReceiver rx(LoadTrackingConfig(root), 0.0);
  root.CheckAllKeysUsed();
  // Target at (0.5, 0.2, 1.2) in T, T rotated by 180 deg: (0.5, -0.2, 1.2) in W; yaw_T 0 -> pi in W.
  // The platform centre is 0.1 m behind the target along x_P (which points to -x_W): x = 0.6.
  const std::string d = Datagram(1, 1.0, {{4, {-0.5, 0.2, 1.2}, 0.0}});
  ASSERT_EQ(rx.OnDatagram(d.data(), d.size(), 1.0), dtrack::Error::kNone);
  tracking_platform_t pl{};
  rx.FillPlatform(1.0, &pl);
  EXPECT_NEAR(pl.x, 1.0 - (-0.5) + 0.1, 1e-6);
  EXPECT_NEAR(pl.y, -0.2, 1e-6);
  EXPECT_NEAR(std::abs(pl.psi), M_PI, 1e-6);
  EXPECT_FALSE(pl.stale);
  tracking_bodies_t bodies{};
  rx.FillBodies(1.0, &bodies);
  ASSERT_EQ(bodies.num_bodies, 1);
  EXPECT_EQ(bodies.bodies[0].id, 4);
  EXPECT_EQ(bodies.bodies[0].role, "platform");
  EXPECT_NEAR(bodies.bodies[0].p_WB[2], 0.0, 1e-6);  // the role frame P sits on the floor
}

TEST(TrackingReceiver, EstimatesLinearAndYawVelocityFromTrackerTime) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  const Eigen::Vector3d v(0.3, -0.2, 0.05);
  const double yaw_rate = 0.5;
  const double dt = 1.0 / 60.0;
  for (int k = 0; k < 60; ++k) {
    const double t = k * dt;
    const std::string d =
        Datagram(100 + k, 5000.0 + t, {{2, Eigen::Vector3d(2, 2, 0) + v * t, yaw_rate * t}});
    // Receive times jitter by +-4 ms; the estimate must use the tracker's timestamps.
    const double jitter = (k % 3 - 1) * 0.004;
    ASSERT_EQ(rx.OnDatagram(d.data(), d.size(), 20.0 + t + jitter), dtrack::Error::kNone);
  }
  tracking_platform_t pl{};
  rx.FillPlatform(20.0 + 59 * dt, &pl);
  EXPECT_NEAR(pl.vx, v.x(), 1e-4);
  EXPECT_NEAR(pl.vy, v.y(), 1e-4);
  EXPECT_NEAR(pl.psi_dot, yaw_rate, 1e-4);
  tracking_bodies_t bodies{};
  rx.FillBodies(20.0 + 59 * dt, &bodies);
  EXPECT_NEAR(bodies.bodies[2].v_WB[2], v.z(), 1e-4);
}

TEST(TrackingReceiver, VelocityIsContinuousAcrossMidnight) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  const double dt = 1.0 / 60.0;
  for (int k = 0; k < 60; ++k) {
    double ts = 86399.5 + k * dt;
    if (ts >= 86400.0) ts -= 86400.0;
    const std::string d = Datagram(k + 1, ts, {{0, Eigen::Vector3d(1.0 + 0.25 * k * dt, 2, 1.3), 0}});
    ASSERT_EQ(rx.OnDatagram(d.data(), d.size(), 1.0 + k * dt), dtrack::Error::kNone);
  }
  tracking_operator_t op{};
  rx.FillOperator(1.0 + 59 * dt, &op);
  EXPECT_NEAR(op.v_WT[0], 0.25, 1e-4);
}

TEST(TrackingReceiver, FlagsABodyStaleAfterTheLimitWithoutFreezingItsAge) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  const double dt = 1.0 / 60.0;
  double t = 0;
  for (int k = 0; k < 10; ++k) {
    t = 1.0 + k * dt;
    const std::string d = Datagram(k + 1, t, {{0, {1.0 + 0.3 * k * dt, 2, 1.3}, 0}});
    rx.OnDatagram(d.data(), d.size(), t);
    EXPECT_EQ(rx.UpdateStale(t) & kTrackingFlagTorsoStale, 0);
  }
  tracking_operator_t op{};
  rx.FillOperator(t + 0.19, &op);
  EXPECT_FALSE(op.stale);
  EXPECT_GT(op.v_WT[0], 0.2);
  EXPECT_EQ(rx.UpdateStale(t + 0.19) & kTrackingFlagTorsoStale, 0);

  rx.FillOperator(t + 0.21, &op);
  EXPECT_TRUE(op.stale);
  EXPECT_NEAR(op.age_s, 0.21, 1e-9);
  EXPECT_EQ(op.v_WT[0], 0.0);  // no velocity is claimed for a body that is not seen
  EXPECT_NE(rx.UpdateStale(t + 0.21) & kTrackingFlagTorsoStale, 0);
  EXPECT_NE(rx.UpdateStale(t + 0.21) & kTrackingFlagNoDatagrams, 0);
  rx.FillOperator(t + 1.5, &op);
  EXPECT_NEAR(op.age_s, 1.5, 1e-9);  // the age keeps growing
  EXPECT_EQ(rx.stale_events(), 2);   // the torso and the datagram stream, once each

  // Seen again: fresh, velocity restarts from zero instead of differencing across the gap.
  const std::string d = Datagram(100, t + 2.0, {{0, {3.0, 2, 1.3}, 0}});
  rx.OnDatagram(d.data(), d.size(), t + 2.0);
  rx.FillOperator(t + 2.0, &op);
  EXPECT_FALSE(op.stale);
  EXPECT_EQ(op.v_WT[0], 0.0);
  EXPECT_NEAR(op.p_WT[0], 3.0 - 2.5, 1e-6);
}

TEST(TrackingReceiver, NeverSeenBodiesAreStaleWithTheirAgeSinceStart) {
  TrackingReceiver rx(DefaultConfig(), 5.0);
  tracking_platform_t pl{};
  rx.FillPlatform(7.5, &pl);
  EXPECT_TRUE(pl.stale);
  EXPECT_NEAR(pl.age_s, 2.5, 1e-12);
  const int32_t flags = rx.UpdateStale(7.5);
  EXPECT_EQ(flags, kTrackingFlagTorsoStale | kTrackingFlagHeadStale | kTrackingFlagPlatformStale |
                       kTrackingFlagNoDatagrams);
  EXPECT_EQ(rx.stale_events(), 0);  // never fresh, so never became stale
}

TEST(TrackingReceiver, CountsUnknownIdsAndUntrackedBodiesWithoutApplyingThem) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  const std::string d = Datagram(1, 1.0, {{9, {1, 1, 1}, 0}, {0, {2, 2, 1.3}, 0}});
  rx.OnDatagram(d.data(), d.size(), 1.0);
  EXPECT_EQ(rx.counters().unknown_ids, 1);
  EXPECT_EQ(rx.counters().measurements, 1);
  const std::string untracked =
      "fr 2\r\nts 1.02\r\n6d 1 [0 -1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]\r\n";
  rx.OnDatagram(untracked.data(), untracked.size(), 1.02);
  EXPECT_EQ(rx.counters().not_tracked, 1);
  tracking_operator_t op{};
  rx.FillOperator(1.02, &op);
  EXPECT_NEAR(op.p_WT[0], -0.5, 1e-6);  // the untracked zeros did not overwrite the pose
  EXPECT_EQ(rx.counters().RejectedTotal(), 1);
}

TEST(TrackingReceiver, RejectsJumpsAndReacquiresAfterARun) {
  TrackingConfig c = DefaultConfig();
  c.reacquire_after = 3;
  TrackingReceiver rx(c, 0.0);
  const double dt = 1.0 / 60.0;
  uint64_t frame = 1;
  auto send = [&](double t, double x) {
    const std::string d = Datagram(frame++, t, {{0, {x, 2, 1.3}, 0}});
    rx.OnDatagram(d.data(), d.size(), t);
  };
  tracking_operator_t op{};
  for (int k = 0; k < 5; ++k) send(k * dt, 1.0);
  send(5 * dt, 2.0);  // 1 m in 17 ms: 60 m/s
  rx.FillOperator(5 * dt, &op);
  EXPECT_NEAR(op.p_WT[0], 1.0 - 2.5, 1e-6);
  EXPECT_EQ(rx.counters().jumps, 1);
  send(6 * dt, 1.001);  // back to normal: accepted, the run of rejections ends
  rx.FillOperator(6 * dt, &op);
  EXPECT_NEAR(op.p_WT[0], 1.001 - 2.5, 1e-6);
  // The body really moved (e.g. the target was re-mounted): after 3 rejections it is re-acquired.
  send(7 * dt, 3.0);
  send(8 * dt, 3.0);
  rx.FillOperator(8 * dt, &op);
  EXPECT_NEAR(op.p_WT[0], 1.001 - 2.5, 1e-6);
  send(9 * dt, 3.0);
  rx.FillOperator(9 * dt, &op);
  EXPECT_NEAR(op.p_WT[0], 3.0 - 2.5, 1e-6);
  EXPECT_EQ(rx.counters().jumps, 3);
  EXPECT_EQ(rx.counters().reacquired, 1);
  EXPECT_EQ(op.v_WT[0], 0.0);  // no velocity spike from the re-acquisition
}

TEST(TrackingReceiver, RejectsFastTurnsAsOutliers) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  std::string d = Datagram(1, 1.0, {{2, {1, 1, 0}, 0.0}});
  rx.OnDatagram(d.data(), d.size(), 1.0);
  d = Datagram(2, 1.0 + 1.0 / 60, {{2, {1, 1, 0}, M_PI / 2}});  // 90 deg in 17 ms
  rx.OnDatagram(d.data(), d.size(), 1.0 + 1.0 / 60);
  EXPECT_EQ(rx.counters().jumps, 1);
  tracking_platform_t pl{};
  rx.FillPlatform(1.02, &pl);
  EXPECT_NEAR(pl.psi, 0.0, 1e-9);
}

TEST(TrackingReceiver, IgnoresReorderedDatagramsAndCountsLostFrames) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  std::string d = Datagram(1010, 1.0, {{0, {1, 2, 1.3}, 0}});
  rx.OnDatagram(d.data(), d.size(), 1.0);
  d = Datagram(1013, 1.05, {{0, {1.01, 2, 1.3}, 0}});
  rx.OnDatagram(d.data(), d.size(), 1.05);
  EXPECT_EQ(rx.counters().lost_frames, 2);
  d = Datagram(1012, 1.033, {{0, {5, 5, 1.3}, 0}});  // late: older frame counter
  rx.OnDatagram(d.data(), d.size(), 1.06);
  EXPECT_EQ(rx.counters().reordered, 1);
  tracking_operator_t op{};
  rx.FillOperator(1.06, &op);
  EXPECT_NEAR(op.p_WT[0], 1.01 - 2.5, 1e-6);
  // A tracker restart (counter far back) is accepted.
  d = Datagram(1, 1.07, {{0, {1.02, 2, 1.3}, 0}});
  rx.OnDatagram(d.data(), d.size(), 1.07);
  rx.FillOperator(1.07, &op);
  EXPECT_NEAR(op.p_WT[0], 1.02 - 2.5, 1e-6);
}

TEST(TrackingReceiver, CountsMalformedDatagramsByReason) {
  TrackingReceiver rx(DefaultConfig(), 0.0);
  const std::string bad[] = {"", "fr 1\r\n6d 1 [0 nan][1 2 3][1 0 0 0 1 0 0 0 1]\r\n",
                             "fr 1\r\n6d 1 [0 1.0][1 2 3][1 0 0 0 1 0", "ts 1.0\r\n",
                             "fr 1\r\n6d 1 [0 1.0][1 2 3][1 0 0 0 1 0 0 0 1]\r\n\x02"};
  for (const std::string& d : bad) EXPECT_NE(rx.OnDatagram(d.data(), d.size(), 1.0), dtrack::Error::kNone);
  const auto& r = rx.counters().rejected;
  EXPECT_EQ(r[static_cast<int>(dtrack::Error::kEmpty)], 1);
  EXPECT_EQ(r[static_cast<int>(dtrack::Error::kNonFinite)], 1);
  EXPECT_EQ(r[static_cast<int>(dtrack::Error::kTruncated)], 1);
  EXPECT_EQ(r[static_cast<int>(dtrack::Error::kMissingFrame)], 1);
  EXPECT_EQ(r[static_cast<int>(dtrack::Error::kMalformed)], 1);
  EXPECT_EQ(rx.counters().RejectedDatagrams(), 5);
  EXPECT_EQ(rx.counters().datagrams, 0);
}

TEST(TrackingConfig, DefaultFileLoadsAndUnknownKeysAreErrors) {
  const char* root_dir = std::getenv("TP_ROOT");
  ASSERT_NE(root_dir, nullptr);
  const ConfigNode root = ConfigNode::LoadFile(std::string(root_dir) + "/config/tracking.yaml");
  const TrackingConfig c = LoadTrackingConfig(root);
  root.CheckAllKeysUsed();
  EXPECT_EQ(c.port, 5000);
  EXPECT_DOUBLE_EQ(c.stale_limit_s, 0.2);
  ASSERT_EQ(c.bodies.size(), 3u);

  const ConfigNode typo = ConfigNode::LoadString("stale_limt_s: 0.1\n", "typo.yaml");
  LoadTrackingConfig(typo);
  EXPECT_THROW(typo.CheckAllKeysUsed(), ConfigError);
}

TEST(TrackingConfig, RejectsDuplicateIdsRolesAndBadRanges) {
  EXPECT_THROW(LoadTrackingConfig(ConfigNode::LoadString(
                   "bodies: [{id: 1, role: platform}, {id: 1, role: operator_head}]")),
               ConfigError);
  EXPECT_THROW(LoadTrackingConfig(ConfigNode::LoadString(
                   "bodies: [{id: 1, role: platform}, {id: 2, role: platform}]")),
               ConfigError);
  EXPECT_THROW(LoadTrackingConfig(ConfigNode::LoadString("bodies: [{id: 1, role: hand}]")),
               ConfigError);
  EXPECT_THROW(LoadTrackingConfig(ConfigNode::LoadString("stale_limit_s: -1")), ConfigError);
  EXPECT_THROW(LoadTrackingConfig(ConfigNode::LoadString("udp: {port: 0}")), ConfigError);
}

TEST(TrackingNode, PublishesTheThreeMessagesAndCountsCutDatagrams) {
  MemoryBus bus;
  Subscriber<tracking_operator_t> op(bus, channels::kTrackingOperator);
  Subscriber<tracking_platform_t> pl(bus, channels::kTrackingPlatform);
  Subscriber<tracking_bodies_t> bodies(bus, channels::kTrackingBodies);
  Subscriber<heartbeat_t> hb(bus, channels::kHeartbeat, {}, Publishers::kMany);
  TrackingNode node(bus, DefaultConfig(), 0.0);
  const std::string d = Datagram(1, 1.0, {{0, {2.5, 3.5, 1.3}, 0}, {2, {2.5, 4.5, 0}, M_PI}});
  node.OnReceived(d.data(), d.size(), static_cast<long>(d.size()), 1.0);
  node.OnReceived(d.data(), 10, 70000, 1.0);  // longer than the receive buffer
  node.Publish(1.01, nullptr);
  bus.HandleAll();
  ASSERT_TRUE(op.Latest());
  EXPECT_NEAR(op.Latest()->msg.p_WT[1], 1.0, 1e-6);
  EXPECT_FALSE(op.Latest()->msg.stale);
  ASSERT_TRUE(pl.Latest());
  EXPECT_NEAR(pl.Latest()->msg.y, 2.0, 1e-6);
  ASSERT_TRUE(bodies.Latest());
  EXPECT_EQ(bodies.Latest()->msg.num_bodies, 3);
  ASSERT_TRUE(hb.Latest());
  EXPECT_EQ(hb.Latest()->msg.process, "tp-tracking");
  EXPECT_EQ(hb.Latest()->msg.rx_messages, 1);
  EXPECT_EQ(hb.Latest()->msg.rx_rejected, 1);
  EXPECT_NE(hb.Latest()->msg.status.find("oversized=1"), std::string::npos)
      << hb.Latest()->msg.status;
  EXPECT_NE(hb.Latest()->msg.flags & kTrackingFlagHeadStale, 0);
}

}  // namespace
}  // namespace tp
