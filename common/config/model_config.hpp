#pragma once
// The models of common/kinematics and common/platform from configuration files. The maths stays
// free of YAML; this layer reads, range-checks and cross-checks the values and names the key.
#include <string>

#include "common/config/config.hpp"
#include "common/kinematics/mounting.hpp"
#include "common/kinematics/vishard7.hpp"
#include "common/platform/platform_geometry.hpp"

namespace tp {

// Reads a model section (keys in config/haptic_arm.yaml, `model:`); every value range-checked and
// the combination checked for consistency. Throws ConfigError naming the key.
Vishard7Model LoadVishard7Model(const ConfigNode& node);

// Reads a `mounting` section (`p_PN_P_m`, `yaw_PN_rad`; absent keys: DefaultVishard7Mounting(side)).
// Throws ConfigError naming the key.
Vishard7Mounting LoadVishard7Mounting(const ConfigNode& node, const std::string& side);

// Reads a `wheels` section (all keys optional, defaults in WheelGeometry); range-checks every
// value and that the wheel positions are distinct and at least 5 cm from the centre. Throws
// ConfigError.
WheelGeometry LoadWheelGeometry(const ConfigNode& wheels);

// Loads the `wheels` section of a platform config file (other sections are left to their
// owners) and checks that section for unknown keys. Throws ConfigError.
WheelGeometry LoadWheelGeometryFile(const std::string& path);

}  // namespace tp
