#include "master/haptic_arm/haptic_arm_config.hpp"

#include <cmath>

#include "common/config/eigen_config.hpp"
#include "common/config/model_config.hpp"
#include "master/haptic_arm/device.hpp"

namespace tp {

namespace {

// `admittance:` (eq. (1) and Euler's equations), defaults from *ad.
void ReadAdmittance(const ConfigNode& a, AdmittanceConfig* ad) {
  ad->mass_horizontal_kg = a.Get("mass_horizontal_kg", ad->mass_horizontal_kg, {0.05, 100.0});
  ad->mass_vertical_kg = a.Get("mass_vertical_kg", ad->mass_vertical_kg, {0.05, 100.0});
  ad->damping_horizontal_Ns_m = a.Get("damping_horizontal_Ns_m", ad->damping_horizontal_Ns_m, {0.0, 1e4});
  ad->damping_vertical_Ns_m = a.Get("damping_vertical_Ns_m", ad->damping_vertical_Ns_m, {0.0, 1e4});
  ad->inertia_kgm2 = GetVector<3>(a, "inertia_kgm2", ad->inertia_kgm2, {1e-4, 10.0});
  ad->damping_rot_Nms_rad = GetVector<3>(a, "damping_rot_Nms_rad", ad->damping_rot_Nms_rad, {0.0, 100.0});
}

// `walls:`, defaults from *wl.
void ReadWalls(const ConfigNode& w, WallConfig* wl) {
  wl->margin_m = w.Get("margin_m", wl->margin_m, {0.0, 0.2});
  wl->stiffness_N_m = w.Get("stiffness_N_m", wl->stiffness_N_m, {0.0, 1e5});
  wl->damping_Ns_m = w.Get("damping_Ns_m", wl->damping_Ns_m, {0.0, 1e4});
  wl->margin_rad = w.Get("margin_rad", wl->margin_rad, {0.0, 1.0});
  wl->stiffness_Nm_rad = w.Get("stiffness_Nm_rad", wl->stiffness_Nm_rad, {0.0, 1e4});
  wl->damping_Nms_rad = w.Get("damping_Nms_rad", wl->damping_Nms_rad, {0.0, 1e3});
}

// `sensor:`, defaults from *sn.
void ReadSensor(const ConfigNode& s, SensorConfig* sn) {
  sn->dead_band_N = s.Get("dead_band_N", sn->dead_band_N, {0.0, 20.0});
  sn->dead_band_Nm = s.Get("dead_band_Nm", sn->dead_band_Nm, {0.0, 2.0});
  sn->handle_mass_kg = s.Get("handle_mass_kg", sn->handle_mass_kg, {0.0, 10.0});
  sn->handle_com_E_m = GetVector<3>(s, "handle_com_E_m", sn->handle_com_E_m, {-0.3, 0.3});
  sn->offset_force_N = GetVector<3>(s, "offset_force_N", sn->offset_force_N, {-500.0, 500.0});
  sn->offset_torque_Nm = GetVector<3>(s, "offset_torque_Nm", sn->offset_torque_Nm, {-50.0, 50.0});
  sn->tare_on_start = s.Get("tare_on_start", sn->tare_on_start);
  sn->tare_duration_s = s.Get("tare_duration_s", sn->tare_duration_s, {0.01, 5.0});
  sn->gravity_m_s2 = s.Get("gravity_m_s2", sn->gravity_m_s2, {0.0, 20.0});
}

}  // namespace

HapticArmConfig LoadHapticArmConfig(const ConfigNode& root, const std::string& side) {
  if (side != "left" && side != "right") {
    throw ConfigError(root.file() + ": side '" + side + "' is not one of: left, right");
  }
  HapticArmConfig c;
  c.side = side;
  c.model = LoadVishard7Model(root.Child("model"));
  c.optimum = ComputeManipulabilityOptimum(c.model);
  ReadAdmittance(root.Child("admittance"), &c.admittance);
  ReadWalls(root.Child("walls"), &c.walls);
  ReadSensor(root.Child("sensor"), &c.sensor);

  const ConfigNode t = root.Child("timeouts");
  c.timeouts.sensor_s = t.Get("sensor_s", c.timeouts.sensor_s, {0.0005, 0.1});
  c.timeouts.platform_s = t.Get("platform_s", c.timeouts.platform_s, {0.001, 1.0});
  c.timeouts.feedback_s = t.Get("feedback_s", c.timeouts.feedback_s, {0.001, 1.0});

  if (root.Has("passivity")) {
    c.passivity.enabled = root.Child("passivity").Get("enabled", c.passivity.enabled);
  }

  c.device_backend = root.Child("device").GetChoice("backend", c.device_backend, HapticDeviceBackends());
  const ConfigNode l = root.Child("loop");
  c.period_s = l.Get("period_s", c.period_s, {1e-4, 0.01});
  c.clock = l.GetChoice("clock", c.clock, {"timer", "sensor"});
  c.heartbeat_hz = l.Get("heartbeat_hz", c.heartbeat_hz, {1.0, 100.0});
  c.rate_limit_margin = l.Get("rate_limit_margin", c.rate_limit_margin, {1.0, 5.0});
  if (c.timeouts.sensor_s < 2 * c.period_s) {
    t.Fail("sensor_s", "must be at least two control periods (loop.period_s)");
  }

  const Vishard7Mounting left = LoadVishard7Mounting(root.Child("left").Child("mounting"), "left");
  const Vishard7Mounting right = LoadVishard7Mounting(root.Child("right").Child("mounting"), "right");
  c.mounting = side == "left" ? left : right;
  return c;
}

}  // namespace tp
