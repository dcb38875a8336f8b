#pragma once
// tp-remote-sim's composition root: the table of remote backends and the loading of
// config/remote_sim.yaml into the node's settings, the world and the robot the file selects.
//
// The file: the world (robot_file, scene_file, base; world.hpp), the node's keys (backend,
// timeouts, publish, loop; RemoteNodeConfig) and one section per backend, named as in the table,
// holding that backend's own settings (`bullet:` physics, grasp, wrist sensor; `kinematic:` its
// period). Only the selected backend's section is read; any other top-level key is refused.
//
// A real robot's driver is one new file (its RemoteRobot and a factory reading its section), one
// line in kRemoteBackends and its section in the config file.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/remote_robot.hpp"
#include "teleoperator/remote_node/remote_node.hpp"
#include "teleoperator/remote_sim/world.hpp"

namespace tp::remote {

// Makes a backend's robot from its own section (every key of it must be known: the factory checks)
// and the world. Throws ConfigError naming file, key and value.
using RemoteBackendFactory = std::unique_ptr<RemoteRobot> (*)(const ConfigNode& section, const RemoteWorld& world);

struct RemoteBackend {
  const char* name;  // the `backend` value and the name of its section
  RemoteBackendFactory make;
};

// `kinematic`: KinematicRobot (teleoperator/remote_model) with the scene's dynamic objects where
// they start; its section: period_s.
std::unique_ptr<RemoteRobot> MakeKinematicRobot(const ConfigNode& section, const RemoteWorld& world);

// The table: `bullet` (RemoteSim, the physics), `kinematic`.
extern const std::array<RemoteBackend, 2> kRemoteBackends;
std::vector<std::string> RemoteBackendNames();

// What tp-remote-sim runs.
struct RemoteSetup {
  RemoteNodeConfig node;
  RemoteWorld world;
  std::unique_ptr<RemoteRobot> robot;  // the backend `node.backend` names, built from its section
};

// Loads a config/remote_sim.yaml-style file (or its parsed root). Throws ConfigError naming the
// file, the key, the value and the choices (an unknown backend, an unknown key in the node's or
// the backend's section, an unknown top-level key).
RemoteSetup LoadRemoteSetup(const std::string& path);
RemoteSetup LoadRemoteSetup(const ConfigNode& root);

}  // namespace tp::remote
