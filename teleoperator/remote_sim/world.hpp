#pragma once
// The world every remote backend is given besides its own section of config/remote_sim.yaml: the
// robot model (`robot_file`), the scene (`scene_file`: what a simulation builds and the objects it
// starts with; a real robot's driver ignores it) and where the base starts in W'
// (`base.initial_pose`). tp-hmd-view reads the same two files.
#include <string>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/robot_model.hpp"
#include "teleoperator/remote_sim/scene.hpp"

namespace tp::remote {

struct RemoteWorld {
  std::string file;                                      // the file it was loaded from
  RemoteRobotModel robot;                                // robot_file (absent: the default model)
  Scene scene;                                           // scene_file (required)
  double initial_x = 0, initial_y = 0, initial_psi = 0;  // X_W'B at start [m, m, rad]
};

// Reads robot_file, scene_file (both relative to the file of `root`) and base.initial_pose
// ([x m, y m, psi deg]); marks only those keys used. Throws ConfigError naming file and key.
RemoteWorld LoadRemoteWorld(const ConfigNode& root);

}  // namespace tp::remote
