#include "master/platform/platform_config.hpp"

#include <cmath>
#include <sstream>

#include "common/can/can_bus.hpp"
#include "common/can/wheel_protocol.hpp"
#include "common/config/model_config.hpp"

namespace tp {
namespace {

constexpr double kDeg = M_PI / 180.0;

// `can:`; throws when the wheel protocol's worst-case bus load at rate_hz is over the limit or
// the status timeout covers less than two cycles.
void ReadCan(const ConfigNode& root, PlatformNodeConfig* c) {
  const ConfigNode can = root.Child("can");
  c->can_backend = can.GetChoice("backend", c->can_backend, CanBackends());
  c->can_interface = can.Get<std::string>("interface", c->can_interface);
  c->can_bitrate = can.Get("bitrate", c->can_bitrate, Range{1e5, 1e6});
  c->status_timeout_s = can.Get("status_timeout_s", c->status_timeout_s, Range{0.005, 1.0});
  c->stale_recovery_s = can.Get("stale_recovery_s", c->stale_recovery_s, Range{0.0, 60.0});
  const wheelcan::BusLoad load = wheelcan::ComputeBusLoad(c->rate_hz, c->can_bitrate);
  if (load.fraction >= wheelcan::kBusLoadLimit) {
    std::ostringstream os;
    os << "worst-case CAN bus load " << 100 * load.fraction << " % at " << c->rate_hz << " Hz and "
       << c->can_bitrate << " bit/s exceeds " << 100 * wheelcan::kBusLoadLimit
       << " %; lower rate_hz or raise can.bitrate";
    root.Fail("rate_hz", os.str());
  }
  if (c->status_timeout_s < 2.0 / c->rate_hz) {
    can.Fail("status_timeout_s", "must cover at least two cycles (2 / rate_hz)");
  }
}

// `arm_workspace:` (the human arm workspace of Fig. 10).
void ReadArmWorkspace(const ConfigNode& ws, ArmWorkspaceConfig* w) {
  w->radius = ws.Get("radius", w->radius, Range{0.2, 1.5});
  w->inner_radius_min = ws.Get("inner_radius_min", w->inner_radius_min, Range{0.0, 1.5});
  w->inner_radius_max = ws.Get("inner_radius_max", w->inner_radius_max, Range{0.05, 1.5});
  w->inner_half_angle = kDeg * ws.Get("inner_half_angle_deg", w->inner_half_angle / kDeg, Range{10, 90});
  if (w->inner_radius_min >= w->inner_radius_max) {
    ws.Fail("inner_radius_min", "must be below inner_radius_max");
  }
  if (w->inner_radius_max > w->radius) ws.Fail("inner_radius_max", "must not exceed radius");
}

// `controller:`; its speed_max within the wheels'.
void ReadController(const ConfigNode& ctl, const WheelGeometry& g, ControllerConfig* k) {
  k->gain_translation = ctl.Get("gain_translation", k->gain_translation, Range{0.01, 20});
  k->gain_rotation = ctl.Get("gain_rotation", k->gain_rotation, Range{0.01, 20});
  k->deadband_translation = ctl.Get("deadband_translation", k->deadband_translation, Range{0, 0.2});
  k->deadband_rotation = kDeg * ctl.Get("deadband_rotation_deg", k->deadband_rotation / kDeg, Range{0, 20});
  k->min_speed = ctl.Get("min_speed", k->min_speed, Range{0, 0.1});
  k->speed_max = ctl.Get("speed_max", k->speed_max, Range{0.01, kPlatformTopSpeed});
  k->yaw_rate_max = ctl.Get("yaw_rate_max", k->yaw_rate_max, Range{0.01, 5});
  k->accel_max = ctl.Get("accel_max", k->accel_max, Range{0.01, 10});
  k->yaw_accel_max = ctl.Get("yaw_accel_max", k->yaw_accel_max, Range{0.01, 20});
  k->stop_decel = ctl.Get("stop_decel", k->stop_decel, Range{0.1, 10});
  k->stop_yaw_decel = ctl.Get("stop_yaw_decel", k->stop_yaw_decel, Range{0.1, 20});
  k->feedforward = ctl.Get("feedforward", k->feedforward, Range{0, 1});
  k->feedforward_time_constant =
      ctl.Get("feedforward_time_constant_s", k->feedforward_time_constant, Range{0, 2});
  if (k->speed_max > g.speed_max) {
    ctl.Fail("speed_max", "exceeds the wheels' speed_max (wheels.speed_max)");
  }
}

// `steering:`; its rate limit within the wheels'.
void ReadSteering(const ConfigNode& st, const WheelGeometry& g, SteeringConfig* s) {
  s->rate_limit = st.Get("rate_limit", s->rate_limit, Range{0.05, 20});
  s->sphere_rate_max = st.Get("sphere_rate_max", s->sphere_rate_max, Range{0.05, 50});
  s->align_full_error = st.Get("align_full_error", s->align_full_error, Range{0.001, 1});
  s->align_stop_error = st.Get("align_stop_error", s->align_stop_error, Range{0.002, 1.5});
  s->align_speed = st.Get("align_speed", s->align_speed, Range{0.0, 2.0});
  s->park_after_s = st.Get("park_after_s", s->park_after_s, Range{0.0, 60.0});
  s->unwind_angle = kDeg * st.Get("unwind_angle_deg", s->unwind_angle / kDeg, Range{0.0, 180.0});
  s->unwind_speed = st.Get("unwind_speed", s->unwind_speed, Range{0.0, 5.0});
  s->flip_share = st.Get("flip_share", s->flip_share, Range{0.0, 0.49});
  s->flip_horizon_s = st.Get("flip_horizon_s", s->flip_horizon_s, Range{0.0, 10.0});
  s->flip_rate_time_constant_s = st.Get("flip_rate_time_constant_s", s->flip_rate_time_constant_s, Range{0.0, 5.0});
  if (s->unwind_angle > 0 && s->unwind_angle < M_PI / 2) {
    st.Fail("unwind_angle_deg", "must be 0 (off) or at least 90 (every wheel direction has an angle within +-90 deg)");
  }
  if (s->rate_limit > g.steer_rate_max) {
    st.Fail("rate_limit", "exceeds the wheels' steer_rate_max (wheels.steer_rate_max)");
  }
  if (s->align_full_error >= s->align_stop_error) {
    st.Fail("align_full_error", "must be below align_stop_error");
  }
}

}  // namespace

PlatformNodeConfig LoadPlatformNodeConfig(const ConfigNode& root) {
  PlatformNodeConfig c;
  c.rate_hz = root.Get("rate_hz", c.rate_hz, Range{250, 500});
  c.geometry = LoadWheelGeometry(root.Child("wheels"));
  ReadCan(root, &c);

  PlatformCycleConfig& cy = c.cycle;
  cy.strategy = root.GetChoice("strategy", "manipulability", {"manipulability", "arm_workspace"}) ==
                        "arm_workspace"
                    ? Strategy::kArmWorkspace
                    : Strategy::kManipulability;

  const ConfigNode opt = root.Child("optimisation");
  c.fallback_d_P = opt.Get("d_P", c.fallback_d_P, Range{0.05, 2.0});
  c.fallback_n_P = opt.Get("n_P", c.fallback_n_P, Range{-1.0, 1.0});
  cy.optimisation.coincident_distance =
      opt.Get("coincident_distance", cy.optimisation.coincident_distance, Range{1e-4, 0.2});
  cy.optimisation.reach_radius = opt.Get("reach_radius", cy.optimisation.reach_radius, Range{0.1, 2.0});

  ReadArmWorkspace(root.Child("arm_workspace"), &cy.arm_workspace);
  ReadController(root.Child("controller"), c.geometry, &cy.controller);
  cy.kappa = root.Child("kinematics").Get("kappa", 0.0, Range{0, 20});
  ReadSteering(root.Child("steering"), c.geometry, &cy.steering);

  const ConfigNode od = root.Child("odometry");
  c.fusion.time_constant_s = od.Get("tracking_time_constant_s", c.fusion.time_constant_s, Range{0.005, 100});
  c.tracking_max_age_s = od.Get("tracking_max_age_s", c.tracking_max_age_s, Range{0.001, 2});
  c.fusion.reset_distance = od.Get("reset_distance", c.fusion.reset_distance, Range{0.01, 10});
  c.fusion.reset_angle = kDeg * od.Get("reset_angle_deg", c.fusion.reset_angle / kDeg, Range{1, 180});

  const ConfigNode in = root.Child("inputs");
  c.handle_timeout_s = in.Get("handle_timeout_s", c.handle_timeout_s, Range{0.002, 1});
  c.operator_timeout_s = in.Get("operator_timeout_s", c.operator_timeout_s, Range{0.01, 5});

  root.CheckAllKeysUsed();
  return c;
}

}  // namespace tp
