#pragma once
// Configuration of tp-platform (config/platform.yaml; keys documented there and in README.md).
#include <string>

#include "common/config/config.hpp"
#include "common/platform/odometry.hpp"
#include "common/platform/platform_cycle.hpp"
#include "common/platform/platform_geometry.hpp"

namespace tp {

struct PlatformNodeConfig {
  double rate_hz = 250;
  WheelGeometry geometry;
  std::string can_backend = "lcm";  // lcm | socketcan
  std::string can_interface = "can0";
  double can_bitrate = 1e6;
  double status_timeout_s = 0.04;
  // A stop latched because a module went silent clears by itself once every module has answered
  // again for this long and nothing is faulted (0: only a TP_ESTOP reset clears it). Faults a
  // module reports always need the reset.
  double stale_recovery_s = 0.5;
  PlatformCycleConfig cycle;
  double fallback_d_P = 0.4, fallback_n_P = 0.2;  // until both arms report their bases
  FusionConfig fusion;
  double tracking_max_age_s = 0.1;
  double handle_timeout_s = 0.05;
  double operator_timeout_s = 0.2;
};

// Reads and range-checks everything (including the bus load of the wheel protocol at rate_hz,
// which must stay below 60 %), then rejects unknown keys. Throws ConfigError naming file and key.
PlatformNodeConfig LoadPlatformNodeConfig(const ConfigNode& root);

}  // namespace tp
