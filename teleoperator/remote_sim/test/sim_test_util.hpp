#pragma once
// Helpers for tests of the remote simulation: scenes written to a temporary directory, a test
// configuration, and hand targets by inverse kinematics.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/geometry/geometry.hpp"
#include "teleoperator/remote_sim/remote_sim.hpp"

namespace tp::remote::testing {

inline std::string SourceRoot() {
  const char* root = std::getenv("TP_ROOT");
  return root ? root : ".";
}

// A fresh directory for one test.
inline std::string TempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("tp_remote_" + name + "_" + std::to_string(::getpid()));  // ctest runs tests side by side
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// A closed, outward-oriented box mesh between lo and hi, as OBJ text.
inline std::string BoxObj(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    s += "v " + std::to_string(i & 1 ? hi.x() : lo.x()) + " " + std::to_string(i & 2 ? hi.y() : lo.y()) +
         " " + std::to_string(i & 4 ? hi.z() : lo.z()) + "\n";
  }
  // Faces counter-clockwise seen from outside (1-based indices).
  s += "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\n"
       "f 2 4 6\nf 4 8 6\n";
  return s;
}

// Writes a scene with a floor, an optional static wall slab and an optional dynamic box, and a
// remote_sim.yaml using it (WriteConfig: its path); MakeConfig returns the Bullet backend's
// configuration from it (sensor noise off unless asked).
struct TestWorld {
  bool wall = false;
  Eigen::Vector3d wall_lo{1.0, -1.0, 0.0}, wall_hi{1.2, 1.0, 2.0};
  bool box = false;
  Eigen::Vector3d box_half{0.2, 0.15, 0.125};
  Eigen::Vector3d box_xyz{0.6, 0.0, 0.5};
  double box_mass = 3.0;
  bool table = false;
  Eigen::Vector3d table_lo{0.35, -0.5, 0.0}, table_hi{1.2, 0.5, 0.70};
  double noise_force = 0.0, noise_torque = 0.0;
  uint64_t seed = 1;
  std::string backend = "bullet";  // the file's `backend`
  std::string extra;  // more YAML for the `bullet:` section (one key per line, unindented)
};

inline std::string WriteConfig(const std::string& dir, const TestWorld& w) {
  WriteFile(dir + "/floor.obj", BoxObj({-5, -5, -0.05}, {5, 5, 0}));
  std::string scene = "name: test\nobjects:\n  - {name: floor, mesh: floor.obj, type: static}\n";
  if (w.wall) {
    WriteFile(dir + "/wall.obj", BoxObj(w.wall_lo, w.wall_hi));
    scene += "  - {name: wall, mesh: wall.obj, type: static, friction: 0.5}\n";
  }
  if (w.table) {
    WriteFile(dir + "/table.obj", BoxObj(w.table_lo, w.table_hi));
    scene += "  - {name: table, mesh: table.obj, type: static, friction: 0.6}\n";
  }
  if (w.box) {
    WriteFile(dir + "/box.obj", BoxObj(-w.box_half, w.box_half));
    scene += "  - {name: box, mesh: box.obj, type: dynamic, friction: 0.6, mass_kg: " +
             std::to_string(w.box_mass) + ", xyz: [" + std::to_string(w.box_xyz.x()) + ", " +
             std::to_string(w.box_xyz.y()) + ", " + std::to_string(w.box_xyz.z()) + "]}\n";
  }
  WriteFile(dir + "/scene.yaml", scene);
  std::string extra;
  for (size_t start = 0; start < w.extra.size();) {
    const size_t end = std::min(w.extra.find('\n', start), w.extra.size());
    extra += "  " + w.extra.substr(start, end - start) + "\n";
    start = end + 1;
  }
  const std::string cfg = "robot_file: " + SourceRoot() + "/config/remote_robot.yaml\n" +
                          "scene_file: scene.yaml\nbackend: " + w.backend + "\nbullet:\n" +
                          "  wrist_sensor: {noise_force_n: " + std::to_string(w.noise_force) +
                          ", noise_torque_nm: " + std::to_string(w.noise_torque) +
                          ", seed: " + std::to_string(w.seed) + "}\n" + extra;
  WriteFile(dir + "/remote_sim.yaml", cfg);
  return dir + "/remote_sim.yaml";
}

inline RemoteSimConfig MakeConfig(const std::string& dir, const TestWorld& w) {
  return LoadRemoteSimConfig(WriteConfig(dir, w));
}

inline Eigen::Isometry3d BasePose(const RemoteSim& sim) {
  return PlanarPose(sim.base().x, sim.base().y, sim.base().psi);
}

// Joint command that puts hand `side` at p_W (hand frame parallel to B), by the inverse function.
inline ArmCommand HandCommand(const RemoteSim& sim, Side side, const Eigen::Vector3d& p_W,
                              double grip = 0.0, uint32_t* ik_flags = nullptr) {
  const RemoteRobotModel& m = sim.config().robot;
  const Eigen::Isometry3d X_WA = BasePose(sim) * m.X_BA(side);
  Eigen::Isometry3d X_AH = Eigen::Isometry3d::Identity();
  X_AH.translation() = X_WA.inverse() * p_W;
  const ArmIkResult ik = ArmInverseKinematics(m.kinematics(side), X_AH, sim.arm(side).q_ref);
  if (ik_flags) *ik_flags = ik.flags;
  ArmCommand c;
  c.q = ik.q;
  c.grip = grip;
  return c;
}

inline void RunFor(RemoteSim& sim, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / sim.config().time_step_s));
  for (int i = 0; i < n; ++i) sim.Step();
}

}  // namespace tp::remote::testing
