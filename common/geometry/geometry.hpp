#pragma once
// Small geometry helpers shared by every module (Eigen types, monogram frame names).
#include <cmath>

#include <Eigen/Geometry>

namespace tp {

// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

// Planar pose (x [m], y [m], psi [rad] about z) as a 3D isometry.
inline Eigen::Isometry3d PlanarPose(double x, double y, double psi) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, 0.0);
  return X;
}

// Heading (rotation about z of the x axis) of a rotation matrix [rad].
inline double Yaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Quaternion <-> (w, x, y, z) arrays as carried in messages.
inline void ToWxyz(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}
inline Eigen::Quaterniond FromWxyz(const double in[4]) {
  return Eigen::Quaterniond(in[0], in[1], in[2], in[3]);
}

}  // namespace tp
