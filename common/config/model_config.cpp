#include "common/config/model_config.hpp"

#include <cmath>
#include <sstream>

#include "common/config/eigen_config.hpp"

namespace tp {
namespace {

constexpr double kDeg = M_PI / 180.0;

// `joints.q1` .. `joints.q7`: limits, speeds and accelerations (q1 in metres of travel, converted
// to motor radians with eq. (4)); throws unless each range is non-empty and the elbow (q3) and
// wrist (q6) stay off their singularities.
void ReadJoints(const ConfigNode& node, Vishard7Model* m) {
  const double k = m->MetresPerRadian();
  const ConfigNode j1 = node.Child("joints").Child("q1");
  m->q_min[0] = j1.Get("min_m", -m->l1 / 2, {-5.0, 5.0}) / k;
  m->q_max[0] = j1.Get("max_m", m->l1 / 2, {-5.0, 5.0}) / k;
  m->qd_max[0] = j1.Get("v_max_m_s", m->qd_max[0] * k, {1e-3, 10.0}) / k;
  m->qdd_max[0] = j1.Get("a_max_m_s2", m->qdd_max[0] * k, {1e-3, 1000.0}) / k;
  for (int i = 1; i < 7; ++i) {
    const std::string name = "q" + std::to_string(i + 1);
    const ConfigNode j = node.Child("joints").Child(name);
    m->q_min[i] = j.Get("min_deg", m->q_min[i] / kDeg, {-720.0, 720.0}) * kDeg;
    m->q_max[i] = j.Get("max_deg", m->q_max[i] / kDeg, {-720.0, 720.0}) * kDeg;
    m->qd_max[i] = j.Get("v_max_rad_s", m->qd_max[i], {1e-3, 100.0});
    m->qdd_max[i] = j.Get("a_max_rad_s2", m->qdd_max[i], {1e-3, 1e4});
  }
  for (int i = 0; i < 7; ++i) {
    if (!(m->q_min[i] < m->q_max[i])) {
      node.Fail("joints.q" + std::to_string(i + 1),
                "min must be smaller than max; fix the joint limits");
    }
  }
  if (m->q_min[2] <= -M_PI || m->q_max[2] >= 0) {
    node.Fail("joints.q3", "q3 limits must lie strictly inside (-180, 0) deg (working elbow, "
                           "away from the folded and stretched singularities)");
  }
  if (m->q_min[5] <= 0 || m->q_max[5] >= M_PI) {
    node.Fail("joints.q6", "q6 limits must lie strictly inside (0, 180) deg (beta = 90 - q6 "
                           "must stay away from the wrist singularity cos(beta) = 0)");
  }
}

// `workspace`; throws unless the admissible set is non-empty at every radius it allows.
void ReadWorkspace(const ConfigNode& node, Vishard7Model* m) {
  const ConfigNode ws = node.Child("workspace");
  m->r_min = ws.Get("r_min_m", m->r_min, {0.0, 5.0});
  m->r_max = ws.Get("r_max_m", m->r_max, {1e-3, 5.0});
  m->x_min = ws.Get("x_min_m", m->x_min, {-5.0, 5.0});
  const AdmissibleBounds radial = ComputeAdmissibleBounds(*m, m->r_min);
  const double r_lo = radial.r_lo, r_hi = radial.r_hi;
  if (!(r_lo < r_hi)) {
    ws.Fail("r_max_m", "the radial workspace [r_min_m, r_max_m] does not overlap the radii the "
                       "q3 limits allow; widen it");
  }
  if (!(m->x_min < r_lo)) ws.Fail("x_min_m", "must be smaller than the smallest admissible radius");
  for (int i = 0; i <= 50; ++i) {
    const double r = r_lo + (r_hi - r_lo) * i / 50.0;
    const AdmissibleBounds b = ComputeAdmissibleBounds(*m, r);
    if (!(b.phi_lo < b.phi_hi)) {
      std::ostringstream os;
      os << "at radius " << r << " m no polar angle satisfies the half plane and the q2/q4 "
         << "limits together; widen joints.q2 / joints.q4 or shrink the workspace";
      node.Fail("joints.q4", os.str());
    }
  }
}

// `peak`: the device's peak forces, speeds and accelerations in Cartesian space.
void ReadPeak(const ConfigNode& pk, Vishard7Model* m) {
  m->force_horizontal_max = pk.Get("force_horizontal_N", m->force_horizontal_max, {0.1, 5000.0});
  m->force_vertical_max = pk.Get("force_vertical_N", m->force_vertical_max, {0.1, 5000.0});
  m->torque_pitch_yaw_max = pk.Get("torque_pitch_yaw_Nm", m->torque_pitch_yaw_max, {0.01, 500.0});
  m->torque_roll_max = pk.Get("torque_roll_Nm", m->torque_roll_max, {0.01, 500.0});
  m->v_horizontal_max = pk.Get("v_horizontal_m_s", m->v_horizontal_max, {1e-3, 10.0});
  m->v_vertical_max = pk.Get("v_vertical_m_s", m->v_vertical_max, {1e-3, 10.0});
  m->w_pitch_yaw_max = pk.Get("w_pitch_yaw_rad_s", m->w_pitch_yaw_max, {1e-3, 100.0});
  m->w_roll_max = pk.Get("w_roll_rad_s", m->w_roll_max, {1e-3, 100.0});
  m->a_horizontal_max = pk.Get("a_horizontal_m_s2", m->a_horizontal_max, {1e-3, 1000.0});
  m->a_vertical_max = pk.Get("a_vertical_m_s2", m->a_vertical_max, {1e-3, 1000.0});
  m->wdot_pitch_yaw_max = pk.Get("wdot_pitch_yaw_rad_s2", m->wdot_pitch_yaw_max, {1e-3, 1e4});
  m->wdot_roll_max = pk.Get("wdot_roll_rad_s2", m->wdot_roll_max, {1e-3, 1e4});
}

}  // namespace

Vishard7Model LoadVishard7Model(const ConfigNode& node) {
  Vishard7Model m;
  const Range pos{1e-3, 5.0};
  m.l1 = node.Get("l1_m", m.l1, pos);
  m.l2 = node.Get("l2_m", m.l2, pos);
  m.l3 = node.Get("l3_m", m.l3, pos);
  m.l4h = node.Get("l4h_m", m.l4h, {0.0, 5.0});
  m.l4v = node.Get("l4v_m", m.l4v, {0.0, 5.0});
  m.l5 = node.Get("l5_m", m.l5, {0.0, 5.0});
  m.l6 = node.Get("l6_m", m.l6, {0.0, 5.0});
  m.l7 = node.Get("l7_m", m.l7, {0.0, 5.0});
  m.lead_m_per_rev = node.Get("lead_m_per_rev", m.lead_m_per_rev, {1e-4, 0.1});
  m.q4_0 = node.Get("q4_0_rad", m.q4_0, {-2 * M_PI, 2 * M_PI});
  ReadJoints(node, &m);
  ReadWorkspace(node, &m);
  ReadPeak(node.Child("peak"), &m);
  return m;
}

Vishard7Mounting LoadVishard7Mounting(const ConfigNode& node, const std::string& side) {
  const Vishard7Mounting d = DefaultVishard7Mounting(side);
  Vishard7Mounting m;
  m.p_PN_P = GetVector<3>(node, "p_PN_P_m", d.p_PN_P, {-3.0, 3.0});
  m.yaw_PN_rad = node.Get("yaw_PN_rad", d.yaw_PN_rad, {-M_PI, M_PI});
  return m;
}

WheelGeometry LoadWheelGeometry(const ConfigNode& wheels) {
  WheelGeometry g;
  const char* names[kPlatformWheels] = {"fl", "fr", "rl", "rr"};
  const ConfigNode pos = wheels.Child("positions");
  for (int i = 0; i < kPlatformWheels; ++i) {
    const auto p = pos.GetList(names[i], {g.p_PW[i].x(), g.p_PW[i].y()}, 2, Range{-2.0, 2.0});
    g.p_PW[i] = Eigen::Vector2d(p[0], p[1]);
    if (g.p_PW[i].norm() < 0.05) {
      pos.Fail(names[i], "wheel closer than 5 cm to the platform centre");
    }
    for (int j = 0; j < i; ++j) {
      if ((g.p_PW[i] - g.p_PW[j]).norm() < 0.05) {
        pos.Fail(names[i], std::string("wheel within 5 cm of wheel ") + names[j]);
      }
    }
  }
  // Range limits match the CAN protocol (|angle| <= pi, |speed| <= 5 m/s, docs/can_protocol.md).
  g.steer_angle_max = wheels.Get("steer_angle_max", g.steer_angle_max, Range{1.7, M_PI});
  g.steer_rate_max = wheels.Get("steer_rate_max", g.steer_rate_max, Range{0.1, 20.0});
  g.steer_accel_max = wheels.Get("steer_accel_max", g.steer_accel_max, Range{0.5, 500.0});
  g.speed_max = wheels.Get("speed_max", g.speed_max, Range{0.1, 5.0});
  g.accel_max = wheels.Get("accel_max", g.accel_max, Range{0.1, 50.0});
  g.encoder_counts_per_m =
      wheels.Get("encoder_counts_per_m", g.encoder_counts_per_m, Range{10.0, 1e7});
  return g;
}

WheelGeometry LoadWheelGeometryFile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  const ConfigNode wheels = root.Child("wheels");
  WheelGeometry g = LoadWheelGeometry(wheels);
  wheels.CheckAllKeysUsed();
  return g;
}

}  // namespace tp
