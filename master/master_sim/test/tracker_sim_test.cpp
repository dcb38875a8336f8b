#include "master/master_sim/tracker_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/geometry/geometry.hpp"
#include "master/tracking/tracking.hpp"

namespace tp {
namespace {

// Truth: the torso walks a circle, the platform drives ahead of it, both turning.
struct Truth {
  Eigen::Isometry3d X_WO, X_WHd, X_WP;
};
Truth At(double t) {
  Truth r;
  const double a = 0.2 * t;
  r.X_WO = PlanarPose(std::cos(a), std::sin(a), a + M_PI / 2);
  r.X_WO.translation().z() = 1.3;
  r.X_WHd = r.X_WO;
  r.X_WHd.translation().z() = 1.7;
  r.X_WP = PlanarPose(1.9 * std::cos(a), 1.9 * std::sin(a), a - M_PI / 2);
  return r;
}

TEST(TrackerSim, ReceiverOutputMatchesTheTruthWithinResolutionAndNoise) {
  // The acceptance figure of issue 6: tp-tracking's output pose is within the 1 mm resolution plus
  // the noise of the simulated truth. Bound: resolution/2 + 4 sigma per axis, sqrt(3) for 3 axes.
  TrackerSimConfig c;
  c.dropout_probability = 0;
  c.occlusion_rate_hz = 0;
  TrackerSim sim(c, 7, 3600.0);
  TrackingReceiver rx(LoadTrackingConfig(ConfigNode::Empty()), 0.0);
  char buf[dtrack::kMaxDatagramBytes];
  const double bound = std::sqrt(3.0) * (c.resolution_m / 2 + 4 * c.position_noise_m);
  double worst_pos = 0, worst_yaw = 0;
  int frames = 0;
  for (int k = 0; k <= 10000; ++k) {
    const double t = k * 0.001;
    if (!sim.Due(t)) continue;
    const Truth tr = At(t);
    const size_t n = sim.MakeDatagram(t, tr.X_WO, tr.X_WHd, tr.X_WP, buf, sizeof(buf));
    ASSERT_GT(n, 0u);
    ASSERT_EQ(rx.OnDatagram(buf, n, 10.0 + t), dtrack::Error::kNone);
    ++frames;
    tracking_operator_t op{};
    tracking_platform_t pl{};
    rx.FillOperator(10.0 + t, &op);
    rx.FillPlatform(10.0 + t, &pl);
    worst_pos = std::max(worst_pos, (Eigen::Vector3d(op.p_WT[0], op.p_WT[1], op.p_WT[2]) -
                                     tr.X_WO.translation()).norm());
    worst_pos = std::max(worst_pos, (Eigen::Vector2d(pl.x, pl.y) - tr.X_WP.translation().head<2>()).norm());
    worst_yaw = std::max(worst_yaw, std::abs(WrapAngle(op.yaw - Yaw(tr.X_WO.linear()))));
    worst_yaw = std::max(worst_yaw, std::abs(WrapAngle(pl.psi - Yaw(tr.X_WP.linear()))));
    ASSERT_FALSE(op.stale);
    ASSERT_TRUE(op.head_valid);
  }
  EXPECT_NEAR(frames, 601, 1);  // 60 Hz over 10 s
  EXPECT_LE(worst_pos, bound);
  EXPECT_GT(worst_pos, c.resolution_m / 4);  // the noise and quantisation are really there
  EXPECT_LE(worst_yaw, 4 * std::sqrt(2.0) * c.angle_noise_rad);
  // The estimated platform velocity matches the truth's (0.2 rad/s on a 1.9 m circle).
  tracking_platform_t pl{};
  rx.FillPlatform(20.0, &pl);
  EXPECT_NEAR(std::hypot(pl.vx, pl.vy), 0.38, 0.03);
  EXPECT_NEAR(pl.psi_dot, 0.2, 0.05);
  EXPECT_EQ(rx.counters().RejectedTotal(), 0);
}

TEST(TrackerSim, QuantisesPositionsToTheResolution) {
  TrackerSimConfig c;
  c.position_noise_m = 0;
  c.dropout_probability = 0;
  c.occlusion_rate_hz = 0;
  TrackerSim sim(c, 1, 0.0);
  char buf[dtrack::kMaxDatagramBytes];
  const Truth tr = At(1.234);
  sim.MakeDatagram(0, tr.X_WO, tr.X_WHd, tr.X_WP, buf, sizeof(buf));
  const dtrack::Frame& f = sim.last_frame();
  ASSERT_EQ(f.num_bodies, 3);
  for (int b = 0; b < 3; ++b) {
    for (int k = 0; k < 3; ++k) {
      const double mm = f.bodies[b].p_TB_mm[k];
      EXPECT_NEAR(mm, std::round(mm), 1e-6);  // whole millimetres
    }
  }
  // Torso in T: W position minus T's origin (-2.5, -2.5, 0), to the nearest millimetre.
  EXPECT_NEAR(f.bodies[0].p_TB_mm.x(), std::round((tr.X_WO.translation().x() + 2.5) * 1000), 1e-6);
}

TEST(TrackerSim, DropsBodiesAtTheConfiguredRateAndOccludesForTheConfiguredTime) {
  TrackerSimConfig c;
  c.dropout_probability = 0.1;
  c.occlusion_rate_hz = 0;
  TrackerSim sim(c, 3, 0.0);
  char buf[dtrack::kMaxDatagramBytes];
  const Truth tr = At(0);
  const int frames = 6000;
  for (int k = 0; k < frames; ++k) sim.MakeDatagram(k / 60.0, tr.X_WO, tr.X_WHd, tr.X_WP, buf, sizeof(buf));
  EXPECT_NEAR(static_cast<double>(sim.dropped_bodies()) / (3 * frames), 0.1, 0.015);

  // A long occlusion makes tp-tracking flag the body stale, and it recovers afterwards.
  TrackerSimConfig o;
  o.dropout_probability = 0;
  o.occlusion_rate_hz = 0.5;
  o.occlusion_duration_s = 0.5;
  TrackerSim occ(o, 9, 0.0);
  TrackingReceiver rx(LoadTrackingConfig(ConfigNode::Empty()), 0.0);
  int stale_frames = 0;
  for (int k = 0; k < 60 * 60; ++k) {
    const double t = k / 60.0;
    const size_t n = occ.MakeDatagram(t, tr.X_WO, tr.X_WHd, tr.X_WP, buf, sizeof(buf));
    rx.OnDatagram(buf, n, t);
    rx.UpdateStale(t);  // once per output cycle, as tp-tracking's node does (counts stale events)
    tracking_platform_t pl{};
    rx.FillPlatform(t, &pl);
    if (pl.stale) ++stale_frames;
  }
  // About 3 body occlusions x 0.5 s per 60 s ... per body, 0.3 s of each is beyond the 0.2 s limit.
  EXPECT_GT(rx.stale_events(), 10);
  EXPECT_GT(stale_frames, 30);
  EXPECT_LT(stale_frames, 60 * 60 / 5);
}

TEST(TrackerSim, IsDeterministicForASeed) {
  TrackerSimConfig c;
  TrackerSim a(c, 42, 100.0), b(c, 42, 100.0);
  char ba[dtrack::kMaxDatagramBytes], bb[dtrack::kMaxDatagramBytes];
  for (int k = 0; k < 300; ++k) {
    const Truth tr = At(k / 60.0);
    const size_t na = a.MakeDatagram(k / 60.0, tr.X_WO, tr.X_WHd, tr.X_WP, ba, sizeof(ba));
    const size_t nb = b.MakeDatagram(k / 60.0, tr.X_WO, tr.X_WHd, tr.X_WP, bb, sizeof(bb));
    ASSERT_EQ(std::string(ba, na), std::string(bb, nb));
  }
}

TEST(TrackerSimConfig, ReadsEveryKey) {
  const ConfigNode n = ConfigNode::LoadString(R"(
rate_hz: 120
host: 239.255.0.9
port: 15010
multicast_ttl: 0
X_WT: {xyz: [0, 0, 0]}
resolution_m: 0.0005
position_noise_m: 0.0
angle_noise_rad: 0.0
dropout_probability: 0.0
occlusion_rate_hz: 0.0
occlusion_duration_s: 0.1
report_untracked: true
ids: {operator_torso: 5, operator_head: 6, platform: 7}
X_PB: {xyz: [0, 0, 1.0]}
)");
  const TrackerSimConfig c = LoadTrackerSimConfig(n);
  n.CheckAllKeysUsed();
  EXPECT_EQ(c.platform_id, 7);
  EXPECT_DOUBLE_EQ(c.rate_hz, 120);
  EXPECT_NEAR(c.X_PB.translation().z(), 1.0, 1e-12);
  EXPECT_THROW(LoadTrackerSimConfig(ConfigNode::LoadString("ids: {operator_torso: 1, operator_head: 1}")),
               ConfigError);
}

}  // namespace
}  // namespace tp
