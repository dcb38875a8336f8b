// Loading config/remote_sim.yaml through the backend table: the node's settings apart from the
// backends', each backend reading only its own section, and bad input refused naming file, key,
// value and the choices.
#include "teleoperator/remote_app/backends.hpp"

#include <gtest/gtest.h>

#include "teleoperator/remote_model/kinematic_robot.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"
#include "teleoperator/remote_sim/test/sim_test_util.hpp"

namespace tp::remote {
namespace {

using testing::SourceRoot;
using testing::TempDir;
using testing::WriteFile;

// A file with the shipped robot and scene and `rest` after them.
std::string File(const std::string& name, const std::string& rest) {
  const std::string path = TempDir(name) + "/remote_sim.yaml";
  WriteFile(path, "robot_file: " + SourceRoot() + "/config/remote_robot.yaml\nscene_file: " + SourceRoot() +
                      "/config/scenes/room5x5.yaml\n" + rest);
  return path;
}

// The error LoadRemoteSetup throws for `path` ("" if it loads).
std::string ErrorOf(const std::string& path) {
  try {
    LoadRemoteSetup(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RemoteBackends, TheTableNamesEachBackendOnce) {
  const std::vector<std::string> names = RemoteBackendNames();
  EXPECT_EQ(names, (std::vector<std::string>{"bullet", "kinematic"}));
}

TEST(RemoteBackends, AFileWithoutNodeKeysGivesTheDefaultsAndTheBulletRobot) {
  const RemoteSetup s = LoadRemoteSetup(File("defaults", ""));
  const RemoteNodeConfig d;
  EXPECT_EQ(s.node.backend, "bullet");
  EXPECT_EQ(s.node.arm_stale_s, d.arm_stale_s);
  EXPECT_EQ(s.node.base_stale_s, d.base_stale_s);
  EXPECT_EQ(s.node.state_rate_hz, d.state_rate_hz);
  EXPECT_EQ(s.node.heartbeat_rate_hz, d.heartbeat_rate_hz);
  EXPECT_EQ(s.node.max_catch_up_steps, d.max_catch_up_steps);
  EXPECT_EQ(s.node.catch_up_backlog_s, d.catch_up_backlog_s);
  ASSERT_NE(dynamic_cast<RemoteSim*>(s.robot.get()), nullptr);
  EXPECT_EQ(s.robot->period_s(), RemoteSimConfig{}.time_step_s);
  EXPECT_EQ(s.world.initial_x, 0.0);
}

TEST(RemoteBackends, TheShippedFileLoadsTheNodesKeysAndTheBulletSection) {
  const RemoteSetup s = LoadRemoteSetup(SourceRoot() + "/config/remote_sim.yaml");
  EXPECT_EQ(s.node.backend, "bullet");
  EXPECT_EQ(s.node.arm_stale_s, 0.02);
  EXPECT_EQ(s.node.base_stale_s, 0.1);
  const auto* sim = dynamic_cast<RemoteSim*>(s.robot.get());
  ASSERT_NE(sim, nullptr);
  EXPECT_EQ(sim->config().grasp_bandwidth_hz, 5.0);  // bullet.grasp, not the default 15
  EXPECT_NEAR(s.robot->base().x, -1.75, 1e-12);     // base.initial_pose, the world's
}

TEST(RemoteBackends, TheKinematicBackendReadsItsOwnSection) {
  const RemoteSetup s = LoadRemoteSetup(File(
      "kinematic", "backend: kinematic\nbase: {initial_pose: [1, 2, 90]}\nkinematic: {period_s: 0.002}\n"
                   "bullet: {physics: {time_step_s: 0.004}}\n"));
  ASSERT_NE(dynamic_cast<KinematicRobot*>(s.robot.get()), nullptr);
  EXPECT_EQ(s.robot->period_s(), 0.002);
  EXPECT_EQ(s.robot->base().x, 1.0);
  EXPECT_NEAR(s.robot->base().psi, M_PI / 2, 1e-12);
  EXPECT_FALSE(s.robot->objects().empty());  // the scene's dynamic objects (the box)
}

TEST(RemoteBackends, AnUnknownBackendIsRefusedNamingFileKeyValueAndTheChoices) {
  const std::string path = File("unknown", "backend: hovercraft\n");
  const std::string e = ErrorOf(path);
  for (const char* part : {"backend", "hovercraft", "bullet, kinematic"})
    EXPECT_NE(e.find(part), std::string::npos) << part << " in: " << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
}

TEST(RemoteBackends, ABadKeyInTheSelectedBackendsSectionIsRefused) {
  const std::string bullet = ErrorOf(File("bad_bullet", "bullet: {grasp: {max_force: 300}}\n"));
  EXPECT_NE(bullet.find("bullet.grasp.max_force"), std::string::npos) << bullet;
  const std::string kin = ErrorOf(File("bad_kinematic", "backend: kinematic\nkinematic: {time_step_s: 0.001}\n"));
  EXPECT_NE(kin.find("kinematic.time_step_s"), std::string::npos) << kin;
  const std::string range = ErrorOf(File("range", "bullet: {physics: {time_step_s: 1.0}}\n"));
  EXPECT_NE(range.find("bullet.physics.time_step_s"), std::string::npos) << range;
}

TEST(RemoteBackends, ASimulationKeyOutsideItsSectionIsRefusedSayingWhereItGoes) {
  const std::string e = ErrorOf(File("moved", "physics: {time_step_s: 0.001}\n"));
  EXPECT_NE(e.find("'physics'"), std::string::npos) << e;
  EXPECT_NE(e.find("its section"), std::string::npos) << e;
}

TEST(RemoteBackends, ABadNodeKeyIsRefused) {
  const std::string e = ErrorOf(File("node", "timeouts: {arm_command: 0.02}\n"));
  EXPECT_NE(e.find("timeouts.arm_command"), std::string::npos) << e;
  const std::string r = ErrorOf(File("node_range", "loop: {max_catch_up_steps: 0}\n"));
  EXPECT_NE(r.find("loop.max_catch_up_steps"), std::string::npos) << r;
  const std::string b = ErrorOf(File("backlog_range", "loop: {catch_up_backlog_s: -0.1}\n"));
  EXPECT_NE(b.find("loop.catch_up_backlog_s"), std::string::npos) << b;
}

}  // namespace
}  // namespace tp::remote
