#include "teleoperator/remote_app/backends.hpp"

#include <algorithm>
#include <set>

#include "teleoperator/remote_model/kinematic_robot.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"

namespace tp::remote {

const std::array<RemoteBackend, 2> kRemoteBackends = {{
    {"bullet", MakeBulletRobot},
    {"kinematic", MakeKinematicRobot},
}};

std::unique_ptr<RemoteRobot> MakeKinematicRobot(const ConfigNode& section, const RemoteWorld& world) {
  const double period_s = section.Get("period_s", 0.001, Range{1e-4, 0.1});
  section.CheckAllKeysUsed();
  KinematicRobotStart start{world.initial_x, world.initial_y, world.initial_psi, {}};
  for (const SceneObject& o : world.scene.objects)
    if (o.type == SceneObjectType::kDynamic) start.objects.push_back(ObjectState{o.name, o.X_WO});
  return std::make_unique<KinematicRobot>(world.robot, period_s, std::move(start));
}

std::vector<std::string> RemoteBackendNames() {
  std::vector<std::string> names;
  for (const RemoteBackend& b : kRemoteBackends) names.emplace_back(b.name);
  return names;
}

namespace {

// The world's and the node's top-level keys; with the backends' sections, all a file may hold.
const std::vector<std::string> kTopLevelKeys = {"robot_file", "scene_file", "base", "backend",
                                                "timeouts", "publish", "loop"};

void CheckTopLevelKeys(const ConfigNode& root, const std::vector<std::string>& backends) {
  for (const std::string& key : root.Keys()) {
    if (std::count(kTopLevelKeys.begin(), kTopLevelKeys.end(), key) ||
        std::count(backends.begin(), backends.end(), key))
      continue;
    std::string known, sections;
    for (const auto& k : kTopLevelKeys) known += (known.empty() ? "" : ", ") + k;
    for (const auto& b : backends) sections += (sections.empty() ? "" : ", ") + b;
    root.Fail(key, "unknown key (misspelt? the keys are " + known + " and one section per backend: " +
                       sections + "; a backend's own settings go in its section)");
  }
}

}  // namespace

RemoteSetup LoadRemoteSetup(const std::string& path) { return LoadRemoteSetup(ConfigNode::LoadFile(path)); }

RemoteSetup LoadRemoteSetup(const ConfigNode& root) {
  const std::vector<std::string> backends = RemoteBackendNames();
  CheckTopLevelKeys(root, backends);
  RemoteSetup s;
  s.node = LoadRemoteNodeConfig(root, backends);
  s.world = LoadRemoteWorld(root);
  for (const RemoteBackend& b : kRemoteBackends)
    if (s.node.backend == b.name) s.robot = b.make(root.Child(b.name), s.world);
  return s;
}

}  // namespace tp::remote
