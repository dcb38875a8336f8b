#include "teleoperator/remote_model/robot_model.hpp"


namespace tp::remote {
namespace {

constexpr double kDeg = M_PI / 180.0;

ArmKinematics DefaultArm(int elbow) {
  ArmKinematics k;
  k.elbow = elbow;
  k.q_min << -0.35, -170 * kDeg, -170 * kDeg, -360 * kDeg, -360 * kDeg, -85 * kDeg, -360 * kDeg;
  k.q_max << 0.35, 170 * kDeg, 170 * kDeg, 360 * kDeg, 360 * kDeg, 85 * kDeg, 360 * kDeg;
  // Table 2 of the paper where it applies (vertical 0.895 m/s, rotational 4.3 / 8.9 rad/s).
  k.qd_max << 0.9, 2.5, 3.0, 4.3, 4.3, 4.3, 8.9;
  k.qdd_max << 9.2, 30.0, 40.0, 120.0, 183.0, 183.0, 318.0;
  return k;
}

ArmVector ToArmVector(const std::vector<double>& v) {
  ArmVector out;
  for (int i = 0; i < kArmDofs; ++i) out[i] = v[i];
  return out;
}
std::vector<double> ToList(const ArmVector& v) { return std::vector<double>(v.data(), v.data() + kArmDofs); }

}  // namespace

Side ParseSide(const std::string& name) {
  if (name == "left") return Side::kLeft;
  if (name == "right") return Side::kRight;
  throw ConfigError("side '" + name + "' is not one of: left, right");
}

RemoteRobotModel::RemoteRobotModel() {
  arm[0] = DefaultArm(+1);  // left arm: elbow towards -y (outward)
  arm[1] = DefaultArm(-1);  // right arm: elbow towards +y (outward)
  link_mass << 3.0, 4.0, 3.0, 1.0, 0.5, 0.5, 1.0;  // ~13 kg like the ViSHaRD7 (Table 2)
  max_effort << 600.0, 150.0, 80.0, 20.0, 11.0, 11.0, 4.8;
}

Eigen::Isometry3d RemoteRobotModel::X_BA(Side s) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const double y = (s == Side::kLeft ? -0.5 : 0.5) * arm_spacing;
  X.translation() = Eigen::Vector3d(arm_offset, y, mount_height);
  return X;
}

ArmVector RemoteRobotModel::HomeConfiguration(Side s) const {
  Eigen::Isometry3d X_AH = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p = home_p_AH_left;
  if (s == Side::kRight) p.y() = -p.y();
  X_AH.translation() = p;
  return ArmInverseKinematics(kinematics(s), X_AH, ArmVector::Zero()).q;
}

namespace {

void LoadBase(const ConfigNode& node, RemoteRobotModel* model) {
  RemoteRobotModel& m = *model;
  const ConfigNode base = node.Child("base");
  m.base_length = base.Get("length_m", m.base_length, Range{0.1, 3.0});
  m.base_width = base.Get("width_m", m.base_width, Range{0.1, 3.0});
  m.base_top = base.Get("top_m", m.base_top, Range{0.05, 2.0});
  m.base_clearance = base.Get("clearance_m", m.base_clearance, Range{0.0, 0.5});
  if (m.base_clearance >= m.base_top) base.Fail("clearance_m", "must be below top_m");
  m.base_mass = base.Get("mass_kg", m.base_mass, Range{1.0, 2000.0});
  m.base_limits.max_speed = base.Get("max_speed_mps", m.base_limits.max_speed, Range{0.01, 5.0});
  m.base_limits.max_accel = base.Get("max_accel_mps2", m.base_limits.max_accel, Range{0.01, 20.0});
  m.base_limits.max_yaw_rate =
      base.Get("max_yaw_rate_radps", m.base_limits.max_yaw_rate, Range{0.01, 10.0});
  m.base_limits.max_yaw_accel =
      base.Get("max_yaw_accel_radps2", m.base_limits.max_yaw_accel, Range{0.01, 50.0});
  m.base_max_force = base.Get("max_force_n", m.base_max_force, Range{1.0, 1e5});
  m.base_max_torque = base.Get("max_torque_nm", m.base_max_torque, Range{1.0, 1e5});
}

// The arm's geometry and its elbow (+1 outward); both arms share it, mirrored.
ArmKinematics LoadArmGeometry(const ConfigNode& arm, ArmKinematics k, int* outward) {
  k.l2 = arm.Get("l2_m", k.l2, Range{0.05, 2.0});
  k.l3 = arm.Get("l3_m", k.l3, Range{0.05, 2.0});
  k.wrist_drop = arm.Get("wrist_drop_m", k.wrist_drop, Range{0.0, 1.0});
  k.q4_0 = arm.Get("q4_0_deg", k.q4_0 / kDeg, Range{-180, 180}) * kDeg;
  const std::string elbow = arm.GetChoice("elbow", "outward", {"outward", "inward"});
  k.reach_min = arm.Get("reach_min_m", k.reach_min, Range{0.01, 2.0});
  k.reach_max = arm.Get("reach_max_m", k.reach_max, Range{0.02, 4.0});
  if (k.reach_max > k.l2 + k.l3 - 1e-3)
    arm.Fail("reach_max_m", "must stay below l2_m + l3_m (the stretched arm is singular)");
  if (k.reach_min < std::abs(k.l2 - k.l3) + 1e-3 || k.reach_min >= k.reach_max)
    arm.Fail("reach_min_m", "must lie in (|l2_m - l3_m|, reach_max_m)");
  k.wrist_beta_max = arm.Get("wrist_beta_max_deg", k.wrist_beta_max / kDeg, Range{1, 89}) * kDeg;
  *outward = elbow == "outward" ? 1 : -1;
  return k;
}

void LoadJointLimits(const ConfigNode& arm, ArmKinematics* kin) {
  ArmKinematics& k = *kin;
  const std::vector<double> lin = arm.GetList("linear_axis_m", {k.q_min[0], k.q_max[0]}, 2,
                                              Range{-2.0, 2.0});
  if (lin[0] >= lin[1]) arm.Fail("linear_axis_m", "needs [lower, upper] with lower < upper");
  std::vector<double> jmin, jmax;
  for (int i = 1; i < kArmDofs; ++i) {
    jmin.push_back(k.q_min[i] / kDeg);
    jmax.push_back(k.q_max[i] / kDeg);
  }
  jmin = arm.GetList("joint_min_deg", jmin, 6, Range{-720, 720});
  jmax = arm.GetList("joint_max_deg", jmax, 6, Range{-720, 720});
  k.q_min[0] = lin[0];
  k.q_max[0] = lin[1];
  for (int i = 1; i < kArmDofs; ++i) {
    k.q_min[i] = jmin[i - 1] * kDeg;
    k.q_max[i] = jmax[i - 1] * kDeg;
    if (k.q_min[i] >= k.q_max[i])
      arm.Fail("joint_min_deg", "joint " + std::to_string(i + 1) + ": min must be below max");
  }
  if (k.q_min[5] < -90 * kDeg || k.q_max[5] > 90 * kDeg)
    arm.Fail("joint_min_deg", "joint 6 must stay within +-90 deg (wrist singularity at cos(q6) = 0)");
  k.qd_max = ToArmVector(arm.GetList("max_velocity", ToList(k.qd_max), 7, Range{1e-3, 100}));
  k.qdd_max = ToArmVector(arm.GetList("max_acceleration", ToList(k.qdd_max), 7, Range{1e-3, 1e4}));
}

void LoadHand(const ConfigNode& node, RemoteRobotModel* model) {
  RemoteRobotModel& m = *model;
  const ConfigNode hand = node.Child("hand");
  m.hand_radius = hand.Get("radius_m", m.hand_radius, Range{0.005, 0.3});
  m.hand_contact_stiffness =
      hand.Get("contact_stiffness_npm", m.hand_contact_stiffness, Range{100.0, 1e7});
  m.hand_contact_damping =
      hand.Get("contact_damping_nspm", m.hand_contact_damping, Range{0.0, 1e5});
  m.hand_friction = hand.Get("friction", m.hand_friction, Range{0.0, 5.0});
}

}  // namespace

RemoteRobotModel LoadRemoteRobotModel(const ConfigNode& node) {
  RemoteRobotModel m;
  LoadBase(node, &m);
  const ConfigNode mount = node.Child("mounting");
  m.mount_height = mount.Get("height_m", m.mount_height, Range{0.2, 2.0});
  m.arm_spacing = mount.Get("spacing_m", m.arm_spacing, Range{0.1, 2.0});
  m.arm_offset = mount.Get("offset_m", m.arm_offset, Range{-1.0, 1.0});

  const ConfigNode arm = node.Child("arm");
  int outward = 1;
  ArmKinematics k = LoadArmGeometry(arm, m.arm[0], &outward);
  LoadJointLimits(arm, &k);
  m.max_effort = ToArmVector(arm.GetList("max_effort", ToList(m.max_effort), 7, Range{1e-3, 1e5}));
  m.link_mass = ToArmVector(arm.GetList("link_mass_kg", ToList(m.link_mass), 7, Range{0.01, 500}));
  const std::vector<double> home = arm.GetList(
      "home_hand_m", {m.home_p_AH_left.x(), m.home_p_AH_left.y(), m.home_p_AH_left.z()}, 3,
      Range{-3, 3});
  m.home_p_AH_left = Eigen::Vector3d(home[0], home[1], home[2]);
  m.arm[0] = k;
  m.arm[0].elbow = outward;
  m.arm[1] = k;
  m.arm[1].elbow = -outward;
  LoadHand(node, &m);
  return m;
}

RemoteRobotModel LoadRemoteRobotModelFile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  RemoteRobotModel m = LoadRemoteRobotModel(root);
  root.CheckAllKeysUsed();
  return m;
}

}  // namespace tp::remote
