#include "teleoperator/remote_sim/world.hpp"

#include <cmath>
#include <vector>

namespace tp::remote {

RemoteWorld LoadRemoteWorld(const ConfigNode& root) {
  RemoteWorld w;
  w.file = root.file();
  if (root.Has("robot_file")) {
    w.robot = LoadRemoteRobotModelFile(ResolveConfigPath(root, root.Require<std::string>("robot_file")));
  }
  w.scene = LoadScene(ResolveConfigPath(root, root.Require<std::string>("scene_file")));
  const ConfigNode base = root.Child("base");
  const std::vector<double> pose = base.GetList("initial_pose", {0, 0, 0}, 3, Range{-1000, 1000});
  w.initial_x = pose[0];
  w.initial_y = pose[1];
  w.initial_psi = pose[2] * M_PI / 180;
  base.CheckAllKeysUsed();
  return w;
}

}  // namespace tp::remote
