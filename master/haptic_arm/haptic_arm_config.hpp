#pragma once
// Configuration of tp-haptic-arm (config/haptic_arm.yaml documents every key with its default).
// Shared with the operator simulation, which reads the same file for the model and the mounting.
#include <string>

#include <Eigen/Geometry>

#include "common/config/config.hpp"
#include "common/kinematics/mounting.hpp"
#include "common/kinematics/vishard7.hpp"

namespace tp {

// Admittance (eq. 1 and Euler's equations). Translational mass/damping per horizontal and vertical
// direction of W; rotational inertia/damping per principal axis of the handle frame E
// (x roll = the handle axis, y pitch, z yaw).
struct AdmittanceConfig {
  double mass_horizontal_kg = 3.0, mass_vertical_kg = 3.0;
  double damping_horizontal_Ns_m = 10.0, damping_vertical_Ns_m = 10.0;
  Eigen::Vector3d inertia_kgm2{0.02, 0.02, 0.02};
  Eigen::Vector3d damping_rot_Nms_rad{0.1, 0.1, 0.1};
};

// Virtual walls: springs/dampers that act on the admittance when the reference enters a band of
// width margin inside the admissible set (workspace boundary and joint limits).
struct WallConfig {
  double margin_m = 0.03, stiffness_N_m = 3000.0, damping_Ns_m = 150.0;
  double margin_rad = 0.15, stiffness_Nm_rad = 20.0, damping_Nms_rad = 1.0;
};

// Force/torque sensor processing: offset (configured, refined by a tare at start), gravity of the
// handle beyond the sensor, dead band.
struct SensorConfig {
  double dead_band_N = 0.5, dead_band_Nm = 0.02;
  double handle_mass_kg = 0.3;
  Eigen::Vector3d handle_com_E_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_force_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_torque_Nm = Eigen::Vector3d::Zero();
  bool tare_on_start = true;
  double tare_duration_s = 0.2;
  double gravity_m_s2 = 9.81;
};

struct TimeoutConfig {
  // HAPTIC_<S>_SENSOR older than this: hold position. 20 ms suits the sim device over LCM on a
  // shared machine; an in-process real driver can use 2-3 periods.
  double sensor_s = 0.02;
  double platform_s = 0.05;   // PLATFORM_STATE older than this: keep the last pose, zero velocity
  double feedback_s = 0.05;   // REMOTE_<S>_WRENCH older than this: drop the feedback term
};

// Time-domain passivity of the channel to the remote hand (common/tdpa): the rendered remote wrench
// is scaled down per axis where it would give out more energy than the remote side put in.
struct PassivityConfig {
  bool enabled = true;
};

struct HapticArmConfig {
  std::string side = "left";        // "left" or "right"
  Vishard7Model model;
  ManipulabilityOptimum optimum;    // derived from model (r_opt, Fig. 8)
  AdmittanceConfig admittance;
  WallConfig walls;
  SensorConfig sensor;
  TimeoutConfig timeouts;
  PassivityConfig passivity;
  Vishard7Mounting mounting;        // of this side
  std::string device_backend = "sim";  // device implementation (device.hpp): "sim" or "ideal"
  double period_s = 0.001;          // control period (1 kHz)
  // "timer": cycles on the loop's own clock; "sensor": a cycle starts as each HAPTIC_<S>_SENSOR
  // arrives (clocked by the device, like libfranka), at most 2 periods apart.
  std::string clock = "sensor";
  double heartbeat_hz = 10.0;
  double rate_limit_margin = 1.2;   // q_ref may change by at most margin * qd_max * dt per cycle

  std::string SideUpper() const { return side == "left" ? "LEFT" : "RIGHT"; }
  int8_t SideIndex() const { return side == "left" ? 0 : 1; }
};

// Reads the whole file's sections (model, admittance, walls, sensor, timeouts, device, loop and
// both `left` and `right` mountings, so CheckAllKeysUsed() on `root` passes afterwards) and returns
// the configuration of `side` ("left" or "right"). Throws ConfigError.
HapticArmConfig LoadHapticArmConfig(const ConfigNode& root, const std::string& side);

}  // namespace tp
