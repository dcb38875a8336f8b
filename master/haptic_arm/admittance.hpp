#pragma once
// The rendered master dynamics (Sec. 4.1, Fig. 6): a minimum mass with damping for translation,
// eq. (1), and a minimum inertia for rotation through Euler's equations, driven by the sum of the
// operator, environment and wall wrenches. The state is the reference pose of the handle in the
// room W; velocity and acceleration limits of Table 2 apply. Allocation free.
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/kinematics/vishard7.hpp"
#include "master/haptic_arm/haptic_arm_config.hpp"

namespace tp {

// Exact zero-order-hold step of m dv/dt = f - d v over dt (f constant during the step):
// updates *v and returns the displacement. d = 0 is the double integrator of eq. (1).
double MassDamperStep(double m, double d, double f, double dt, double* v);

enum AdmittanceFlag : uint32_t {
  kAdmVelocityLimit = 1u << 0,
  kAdmAccelerationLimit = 1u << 1,
};

class Admittance {
 public:
  Admittance(const AdmittanceConfig& config, const Vishard7Model& model);

  // Starts at rest at the given pose (handle E in W).
  void Reset(const Eigen::Vector3d& p_WE_W, const Eigen::Matrix3d& R_WE);

  // Advances by dt under the force f_W (in W, at E) and the torque tau_E (in E). Translation:
  // M_T a = f - D_T v (eq. 1 with damping). Rotation (Euler's equations in E):
  // M_R w_dot + w x (M_R w) = tau - D_R w. Then limits the acceleration and the velocity to the
  // model's Table 2 values (horizontal/vertical; roll about x_E, pitch/yaw about y_E/z_E),
  // keeping the direction. Returns AdmittanceFlag bits.
  uint32_t Step(double dt, const Eigen::Vector3d& f_W, const Eigen::Vector3d& tau_E);

  const Eigen::Vector3d& p_W() const { return p_W_; }
  const Eigen::Vector3d& v_W() const { return v_W_; }
  const Eigen::Matrix3d& R_WE() const { return R_WE_; }
  const Eigen::Vector3d& w_E() const { return w_E_; }   // angular velocity of E in W, in E

  // Overwrites the state (projection onto the admissible set, velocity scaling).
  void SetPose(const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_WE);
  void SetVelocity(const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_E);

 private:
  // The two halves of Step(), each returning its kAdm* flags: p_W_, v_W_ under f_W (eq. (1)),
  // and R_WE_, w_E_ under tau_E (Euler's equations).
  uint32_t StepTranslation(double dt, const Eigen::Vector3d& f_W);
  uint32_t StepRotation(double dt, const Eigen::Vector3d& tau_E);

  AdmittanceConfig config_;
  Eigen::Vector3d w_max_E_, wdot_max_E_;  // per-axis rotational limits in E (roll, pitch, yaw)
  double v_h_max_, v_v_max_, a_h_max_, a_v_max_;
  Eigen::Vector3d p_W_ = Eigen::Vector3d::Zero(), v_W_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WE_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_E_ = Eigen::Vector3d::Zero();
};

}  // namespace tp
