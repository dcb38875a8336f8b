// tp-tracking's datagram path behind the socket (TrackingReceiver: parse, body mapping, velocity
// estimation, staleness, the published messages): the input is a sequence of datagrams, each with
// a receive-time step, fed to a receiver of the shipped configuration. Whatever arrives, every
// number it publishes is finite, every published orientation a unit quaternion, every age >= 0,
// and nothing crashes or allocates without bound.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "master/tracking/tracking.hpp"

namespace {

void CheckFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) std::abort();
}

void CheckUnit(const double* q) {
  const double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (std::abs(n - 1.0) > 1e-6) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const tp::TrackingConfig config = tp::LoadTrackingConfig(tp::ConfigNode::Empty());
  tp::TrackingReceiver rx(config, 100.0);
  double now = 100.0;
  // Datagrams: [time step in ms (1 byte)] [length (2 bytes, big-endian)] [bytes] ...
  size_t at = 0;
  for (int k = 0; k < 64 && at + 3 <= size; ++k) {
    now += data[at] * 1e-3;
    const size_t len = std::min<size_t>((size_t{data[at + 1]} << 8) | data[at + 2], size - at - 3);
    at += 3;
    rx.OnDatagram(reinterpret_cast<const char*>(data + at), len, now);
    at += len;
    rx.UpdateStale(now);
    tp::tracking_operator_t op{};
    tp::tracking_platform_t pl{};
    rx.FillOperator(now, &op);
    rx.FillPlatform(now, &pl);
    CheckFinite(op.p_WT, 3);
    CheckFinite(op.v_WT, 3);
    CheckFinite(op.p_WSl, 3);
    CheckFinite(op.p_WSr, 3);
    CheckFinite(op.p_WHead, 3);
    CheckFinite(&op.yaw, 1);
    CheckUnit(op.quat_WT);
    const double platform[] = {pl.x, pl.y, pl.psi, pl.vx, pl.vy, pl.psi_dot};
    CheckFinite(platform, 6);
    if (!(op.age_s >= 0) || !(pl.age_s >= 0)) std::abort();
  }
  return 0;
}
