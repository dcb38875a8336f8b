#pragma once
// Scenes and robot states for the head view's tests.
#include <string>

#include <Eigen/Geometry>

#include "teleoperator/remote_model/robot_model.hpp"
#include "teleoperator/remote_sim/scene.hpp"
#include "tp/remote_state_t.hpp"

namespace tp::hmd::testing {

// An axis-aligned cube of edge `edge` centred at p_R, as a static scene object.
inline remote::SceneObject CubeObject(const std::string& name, const Eigen::Vector3d& p_R, double edge) {
  remote::SceneObject o;
  o.name = name;
  o.X_WO.translation() = p_R;
  const double h = 0.5 * edge;
  for (int i = 0; i < 8; ++i)
    o.mesh.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  o.mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                      {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return o;
}

// REMOTE_STATE of the default robot at base pose (x, y, psi) with both arms at home; the hand
// points filled in from the model's forward kinematics.
inline remote_state_t HomeState(double x, double y, double psi) {
  const remote::RemoteRobotModel model;
  remote_state_t s{};
  s.utime = 1;
  s.base_x = x;
  s.base_y = y;
  s.base_psi = psi;
  Eigen::Isometry3d X_RB = Eigen::Isometry3d::Identity();
  X_RB.translation() = Eigen::Vector3d(x, y, 0);
  X_RB.linear() = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (remote::Side side : remote::kSides) {
    const remote::ArmVector q = model.HomeConfiguration(side);
    const Eigen::Vector3d p = X_RB * model.X_BA(side) * remote::ArmForwardKinematics(model.kinematics(side), q).translation();
    double* qs = side == remote::Side::kLeft ? s.q_left : s.q_right;
    double* ps = side == remote::Side::kLeft ? s.p_WH_left : s.p_WH_right;
    for (int j = 0; j < remote::kArmDofs; ++j) qs[j] = q[j];
    for (int k = 0; k < 3; ++k) ps[k] = p[k];
  }
  return s;
}

}  // namespace tp::hmd::testing
