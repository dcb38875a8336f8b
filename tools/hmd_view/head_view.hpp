#pragma once
// What the operator sees (paper Sec. 5: an HMD shows the remote environment according to the
// operator's tracked position and gaze, 1280 x 1024 at 30 Hz): the remote world W' rendered from
// the operator's head, mapped into W' the way the hands are (the site offset X_W'W of
// config/teleop_arm.yaml), with the room and its objects from the scene's meshes, the remote robot
// in its measured pose (REMOTE_STATE: base, both arms link by link, hands) and the objects where
// REMOTE_STATE says they are.
//
// Frames: Hd the tracked head target (as the torso O: x forward, y left, z up), E the eye (Hd moved
// by eye.offset_m, pitched down by gaze_pitch_deg about y_Hd), C the camera (OpenCV: x right, y
// down, z along the gaze; see gl_renderer.hpp for the pinhole model).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "common/config/config.hpp"
#include "teleoperator/remote_model/robot_model.hpp"
#include "teleoperator/remote_sim/scene.hpp"
#include "tools/hmd_view/gl_renderer.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/tracking_bodies_t.hpp"

namespace tp::hmd {

struct HeadViewConfig {
  CameraModel camera;                 // 1280 x 1024, 90 deg horizontal by default
  double rate_hz = 30;                // frames per second (live and video)
  Eigen::Vector3d p_HdE_Hd{0.08, 0.0, -0.10};  // eye from the tracked head target, in Hd [m]
  double eye_height_m = 0;            // > 0: the eye at this height above the floor instead
  double gaze_pitch_deg = 30;         // gaze below the head's x axis (an operator looks at his hands)
  double head_stale_s = 0.5;          // live: an older head pose is drawn with a warning
  double remote_stale_s = 0.5;        // live: an older REMOTE_STATE likewise
  Eigen::Isometry3d X_RW = Eigen::Isometry3d::Identity();  // X_W'W, the site offset
  std::string scene_file;             // resolved paths
  std::string robot_file;
  Eigen::Vector3f sky_rgb{0.78f, 0.84f, 0.90f};
  std::map<std::string, Eigen::Vector3f> colours;  // by scene object or robot part name
  std::string codec = "mp4v";         // FOURCC of head_view.mp4 (mp4v: MPEG-4 part 2; avc1: H.264)
};

// Reads config/hmd_view.yaml (keys documented there). The scene and robot files are those of
// `remote_sim_config`, the site offset that of `teleop_config`, so the view maps the head as
// tp-teleop-arm maps the hands. Throws ConfigError naming file and key.
HeadViewConfig LoadHeadViewConfig(const ConfigNode& root);
// The default configuration (config/hmd_view.yaml under TP_ROOT or the source tree).
std::string DefaultHeadViewConfigFile();

// The pose of the head target in W from TRACKING_BODIES (role "operator_head", not stale, finite,
// unit quaternion), if the message has one.
std::optional<Eigen::Isometry3d> HeadPose(const tracking_bodies_t& m);
// The camera C in W' for the head target X_WHd (in W).
Eigen::Isometry3d CameraPose(const HeadViewConfig& config, const Eigen::Isometry3d& X_WHd);

// Validates REMOTE_STATE for drawing: tp-report's checks plus finite joint positions.
std::string ValidateRemoteStateForView(const remote_state_t& m);

// One box or sphere of the robot drawing, in W'.
struct RobotPart {
  std::string name;            // chassis, column, carriage, link2, link3, wrist, hand_left, hand_right
  bool sphere = false;         // else a box
  Eigen::Matrix4d X_RM = Eigen::Matrix4d::Identity();  // unit shape to W' (scale included)
};
// The robot's parts at the measured base pose and joint positions, laid out as tp-remote-sim's
// Bullet bodies: chassis with the two linear-axis columns, per arm the carriage at the SCARA plane,
// links 2 and 3, the vertical wrist link down to the hand H, and the hand sphere at H.
std::vector<RobotPart> RobotParts(const remote::RemoteRobotModel& model, const remote_state_t& state);

// The scene, the robot model and the renderer together. Not thread-safe; create, render and
// destroy on one thread (the GL context is current there).
class HeadView {
 public:
  // Throws like GlRenderer (no EGL) and std::invalid_argument for empty meshes.
  HeadView(const HeadViewConfig& config, const remote::Scene& scene,
           const remote::RemoteRobotModel& robot);
  // Loads the scene and robot files named in config.
  explicit HeadView(const HeadViewConfig& config);
  // Renders W' from the camera X_RC. Without a state, the robot is not drawn and dynamic objects
  // stay at their scene poses. The image is valid until the next call.
  const cv::Mat& Render(const Eigen::Isometry3d& X_RC, const remote_state_t* state);
  const GlRenderer& renderer() const { return *renderer_; }
  const HeadViewConfig& config() const { return config_; }

 private:
  struct Object {
    std::string name;
    int mesh = -1;
    bool dynamic = false;
    Eigen::Isometry3d X_RO;
    Eigen::Vector3f rgb;
  };
  Eigen::Vector3f Colour(const std::string& name) const;
  HeadViewConfig config_;
  remote::RemoteRobotModel robot_;
  std::unique_ptr<GlRenderer> renderer_;
  std::vector<Object> objects_;
  int cube_ = -1, sphere_ = -1;
  std::vector<DrawItem> items_;
};

// Writes a one-line note into the image's top left corner (live and video: stale inputs).
void DrawNote(cv::Mat* image, const std::string& text);

}  // namespace tp::hmd
