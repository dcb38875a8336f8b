#include "tools/hmd_view/head_view.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "common/runtime/messages.hpp"
#include "tools/report/session.hpp"

namespace tp::hmd {
namespace {

Eigen::Vector3f ReadColour(const ConfigNode& node, const std::string& key) {
  const std::vector<double> c = node.GetList(key, {}, 3, Range{0.0, 1.0});
  return Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
}

// A box of size (sx, sy, sz) centred at p_A, turned by yaw about z, in the frame X_RA.
Eigen::Matrix4d BoxIn(const Eigen::Isometry3d& X_RA, const Eigen::Vector3d& p_A, double yaw,
                      const Eigen::Vector3d& size) {
  Eigen::Isometry3d X_AM = Eigen::Isometry3d::Identity();
  X_AM.translation() = p_A;
  X_AM.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return (X_RA * X_AM).matrix() * Eigen::Vector4d(size.x(), size.y(), size.z(), 1.0).asDiagonal().toDenseMatrix();
}

TriangleSoup Soup(const remote::Mesh& mesh) {
  TriangleSoup t;
  t.reserve(mesh.triangles.size() * 3);
  for (const auto& tri : mesh.triangles)
    for (int i : tri) t.push_back(mesh.vertices[i].cast<float>());
  return t;
}

}  // namespace

std::string DefaultHeadViewConfigFile() {
  const char* root = std::getenv("TP_ROOT");
  return (std::filesystem::path(root && *root ? root : TP_SOURCE_DIR) / "config" / "hmd_view.yaml").string();
}

HeadViewConfig LoadHeadViewConfig(const ConfigNode& root) {
  HeadViewConfig c;
  const ConfigNode image = root.Child("image");
  c.camera.width = image.Get("width_px", c.camera.width, Range{16, 8192});
  c.camera.height = image.Get("height_px", c.camera.height, Range{16, 8192});
  c.camera.fov_h_deg = image.Get("fov_h_deg", c.camera.fov_h_deg, Range{10, 160});
  c.camera.near_m = image.Get("near_m", c.camera.near_m, Range{0.001, 1.0});
  c.camera.far_m = image.Get("far_m", c.camera.far_m, Range{2.0, 1000.0});
  c.rate_hz = root.Get("rate_hz", c.rate_hz, Range{1, 240});
  const ConfigNode eye = root.Child("eye");
  const std::vector<double> p = eye.GetList("offset_m", {c.p_HdE_Hd.x(), c.p_HdE_Hd.y(), c.p_HdE_Hd.z()}, 3,
                                            Range{-1.0, 1.0});
  c.p_HdE_Hd = Eigen::Vector3d(p[0], p[1], p[2]);
  c.eye_height_m = eye.Get("height_m", c.eye_height_m, Range{0.0, 5.0});
  c.gaze_pitch_deg = eye.Get("gaze_pitch_deg", c.gaze_pitch_deg, Range{-89, 89});
  const ConfigNode stale = root.Child("stale");
  c.head_stale_s = stale.Get("head_s", c.head_stale_s, Range{0.01, 60});
  c.remote_stale_s = stale.Get("remote_state_s", c.remote_stale_s, Range{0.01, 60});
  const ConfigNode video = root.Child("video");
  c.codec = video.Get<std::string>("codec", c.codec);
  if (c.codec.size() != 4) video.Fail("codec", "must be a four-character code such as mp4v or avc1");
  if (root.Has("sky_rgb")) c.sky_rgb = ReadColour(root, "sky_rgb");
  if (root.Has("colours")) {
    const ConfigNode colours = root.Child("colours");
    for (const std::string& name : colours.Keys()) c.colours[name] = ReadColour(colours, name);
  }

  // The remote world and robot as tp-remote-sim loads them, the head mapped as tp-teleop-arm maps
  // the hands (their files are read for these keys only).
  const std::string sim_file =
      ResolveConfigPath(root, root.Get<std::string>("remote_sim_config", "remote_sim.yaml"));
  const ConfigNode sim = ConfigNode::LoadFile(sim_file);
  c.scene_file = ResolveConfigPath(sim, sim.Require<std::string>("scene_file"));
  c.robot_file = ResolveConfigPath(sim, sim.Require<std::string>("robot_file"));
  const std::string teleop_file =
      ResolveConfigPath(root, root.Get<std::string>("teleop_config", "teleop_arm.yaml"));
  const ConfigNode teleop = ConfigNode::LoadFile(teleop_file);
  if (teleop.Has("site_offset")) {
    const ConfigNode s = teleop.Child("site_offset");
    const double yaw = s.Get<double>("yaw_deg", 0.0, Range{-360, 360}) * M_PI / 180.0;
    c.X_RW.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    c.X_RW.translation() = Eigen::Vector3d(s.Get<double>("x_m", 0.0, Range{-1e4, 1e4}),
                                           s.Get<double>("y_m", 0.0, Range{-1e4, 1e4}), 0.0);
  }
  root.CheckAllKeysUsed();
  return c;
}

std::optional<Eigen::Isometry3d> HeadPose(const tracking_bodies_t& m) {
  for (const tracking_body_t& b : m.bodies) {
    if (b.role != "operator_head" || b.stale || !AllFinite(b.p_WB) || !AllFinite(b.quat_WB)) continue;
    const Eigen::Quaterniond q(b.quat_WB[0], b.quat_WB[1], b.quat_WB[2], b.quat_WB[3]);
    if (std::abs(q.norm() - 1.0) > 1e-3) continue;
    if (Eigen::Vector3d(b.p_WB[0], b.p_WB[1], b.p_WB[2]).cwiseAbs().maxCoeff() > 1e3) continue;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = q.normalized().toRotationMatrix();
    X.translation() = Eigen::Vector3d(b.p_WB[0], b.p_WB[1], b.p_WB[2]);
    return X;
  }
  return std::nullopt;
}

Eigen::Isometry3d CameraPose(const HeadViewConfig& config, const Eigen::Isometry3d& X_WHd) {
  Eigen::Isometry3d X_HdE = Eigen::Isometry3d::Identity();
  X_HdE.translation() = config.p_HdE_Hd;
  X_HdE.linear() = Eigen::AngleAxisd(config.gaze_pitch_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())
                       .toRotationMatrix();
  // C from E: z_C = x_E (the gaze), x_C = -y_E (right), y_C = -z_E (down).
  Eigen::Matrix3d R_EC;
  R_EC.col(0) = -Eigen::Vector3d::UnitY();
  R_EC.col(1) = -Eigen::Vector3d::UnitZ();
  R_EC.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d X_EC = Eigen::Isometry3d::Identity();
  X_EC.linear() = R_EC;
  Eigen::Isometry3d X_RC = config.X_RW * X_WHd * X_HdE * X_EC;
  if (config.eye_height_m > 0) X_RC.translation().z() = config.eye_height_m;
  return X_RC;
}

std::string ValidateRemoteStateForView(const remote_state_t& m) {
  std::string why = report::ValidateRemoteState(m);
  if (why.empty() && (!AllFinite(m.q_left) || !AllFinite(m.q_right))) why = "joint positions not finite";
  return why;
}

std::vector<RobotPart> RobotParts(const remote::RemoteRobotModel& m, const remote_state_t& state) {
  std::vector<RobotPart> parts;
  Eigen::Isometry3d X_RB = Eigen::Isometry3d::Identity();
  X_RB.translation() = Eigen::Vector3d(state.base_x, state.base_y, 0.0);
  X_RB.linear() = Eigen::AngleAxisd(state.base_psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double chassis_h = m.base_top - m.base_clearance;
  parts.push_back({"chassis", false,
                   BoxIn(X_RB, Eigen::Vector3d(0, 0, m.base_clearance + 0.5 * chassis_h), 0.0,
                         Eigen::Vector3d(m.base_length, m.base_width, chassis_h))});
  const remote::ArmKinematics& kl = m.kinematics(remote::Side::kLeft);
  const double column_top = m.mount_height + kl.wrist_drop + kl.q_max[0] + 0.05;
  for (remote::Side s : remote::kSides) {
    const Eigen::Vector3d p_BA = m.X_BA(s).translation();
    parts.push_back({"column", false,
                     BoxIn(X_RB, Eigen::Vector3d(p_BA.x(), p_BA.y(), 0.5 * (column_top + m.base_top)), 0.0,
                           Eigen::Vector3d(0.08, 0.08, column_top - m.base_top))});
  }
  for (remote::Side s : remote::kSides) {
    const remote::ArmKinematics& k = m.kinematics(s);
    const double* qa = s == remote::Side::kLeft ? state.q_left : state.q_right;
    remote::ArmVector q;
    for (int j = 0; j < remote::kArmDofs; ++j) q[j] = qa[j];
    const Eigen::Isometry3d X_RA = X_RB * m.X_BA(s);
    const Eigen::Vector3d p_AH = remote::ArmForwardKinematics(k, q).translation();
    const double z_scara = q[0] + k.wrist_drop;
    const Eigen::Vector3d elbow(k.l2 * std::cos(q[1]), k.l2 * std::sin(q[1]), z_scara);
    const Eigen::Vector3d wrist(p_AH.x(), p_AH.y(), z_scara);
    parts.push_back({"carriage", false, BoxIn(X_RA, Eigen::Vector3d(0, 0, z_scara), q[1], Eigen::Vector3d::Constant(0.12))});
    parts.push_back({"link2", false, BoxIn(X_RA, 0.5 * elbow + Eigen::Vector3d(0, 0, 0.5 * z_scara), q[1],
                                           Eigen::Vector3d(k.l2, 0.06, 0.05))});
    parts.push_back({"link3", false, BoxIn(X_RA, 0.5 * (elbow + wrist), q[1] + q[2],
                                           Eigen::Vector3d(k.l3, 0.06, 0.05))});
    parts.push_back({"wrist", false, BoxIn(X_RA, Eigen::Vector3d(p_AH.x(), p_AH.y(), q[0] + 0.5 * k.wrist_drop),
                                           q[1] + q[2] + q[3], Eigen::Vector3d(0.04, 0.04, k.wrist_drop))});
    Eigen::Matrix4d X_RM = Eigen::Matrix4d::Identity();
    X_RM.topLeftCorner<3, 3>() *= m.hand_radius;
    X_RM.topRightCorner<3, 1>() = X_RA * p_AH;
    parts.push_back({std::string("hand_") + remote::SideName(s), true, X_RM});
  }
  return parts;
}

HeadView::HeadView(const HeadViewConfig& config, const remote::Scene& scene,
                   const remote::RemoteRobotModel& robot)
    : config_(config), robot_(robot), renderer_(std::make_unique<GlRenderer>(config.camera)) {
  cube_ = renderer_->AddMesh(UnitCube());
  sphere_ = renderer_->AddMesh(UnitSphere());
  for (const remote::SceneObject& o : scene.objects) {
    objects_.push_back(Object{o.name, renderer_->AddMesh(Soup(o.mesh)),
                              o.type == remote::SceneObjectType::kDynamic, o.X_WO, Colour(o.name)});
  }
}

HeadView::HeadView(const HeadViewConfig& config)
    : HeadView(config, remote::LoadScene(config.scene_file),
               remote::LoadRemoteRobotModelFile(config.robot_file)) {}

Eigen::Vector3f HeadView::Colour(const std::string& name) const {
  auto it = config_.colours.find(name);
  return it != config_.colours.end() ? it->second : Eigen::Vector3f(0.65f, 0.65f, 0.65f);
}

const cv::Mat& HeadView::Render(const Eigen::Isometry3d& X_RC, const remote_state_t* state) {
  items_.clear();
  for (const Object& o : objects_) {
    Eigen::Isometry3d X_RO = o.X_RO;
    if (o.dynamic && state) {
      for (const remote_object_t& s : state->objects) {
        if (s.name != o.name) continue;
        X_RO.linear() = Eigen::Quaterniond(s.quat[0], s.quat[1], s.quat[2], s.quat[3]).normalized().toRotationMatrix();
        X_RO.translation() = Eigen::Vector3d(s.p[0], s.p[1], s.p[2]);
      }
    }
    items_.push_back(DrawItem{o.mesh, X_RO.matrix(), o.rgb});
  }
  if (state) {
    for (const RobotPart& p : RobotParts(robot_, *state))
      items_.push_back(DrawItem{p.sphere ? sphere_ : cube_, p.X_RM, Colour(p.name)});
  }
  return renderer_->Render(X_RC, items_, config_.sky_rgb);
}

void DrawNote(cv::Mat* image, const std::string& text) {
  const double scale = image->cols / 1280.0;
  const cv::Point at(static_cast<int>(12 * scale), static_cast<int>(34 * scale));
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.9 * scale, cv::Scalar(0, 0, 0),
              std::max(1, static_cast<int>(5 * scale)), cv::LINE_AA);
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.9 * scale, cv::Scalar(80, 220, 255),
              std::max(1, static_cast<int>(2 * scale)), cv::LINE_AA);
}

}  // namespace tp::hmd
