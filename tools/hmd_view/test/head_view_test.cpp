// The head view against the pinhole camera model, the depth order and the configuration.
#include "tools/hmd_view/head_view.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "common/config/config.hpp"
#include "tools/hmd_view/test/view_test_util.hpp"

namespace tp::hmd {
namespace {

using testing::CubeObject;
using testing::HomeState;

// Pixels whose colour is pure red (the shading scales it, haze is nil within 6 m).
cv::Mat RedMask(const cv::Mat& bgr) {
  cv::Mat mask;
  cv::inRange(bgr, cv::Scalar(0, 0, 30), cv::Scalar(8, 8, 255), mask);
  return mask;
}

// A head at (1, 0, 1.6) in W facing +x, the remote world shifted by (10, 0) and turned 90 deg:
// in W' the head is at (10, 1, 1.6) facing +y, the eye (0.08 forward, 0.1 down) at (10, 1.08, 1.5).
HeadViewConfig TurnedSite(double gaze_pitch_deg) {
  HeadViewConfig c;
  c.X_RW.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.X_RW.translation() = Eigen::Vector3d(10, 0, 0);
  c.gaze_pitch_deg = gaze_pitch_deg;
  c.colours["box"] = Eigen::Vector3f(1, 0, 0);
  c.colours["plate"] = Eigen::Vector3f(0, 1, 0);
  return c;
}
Eigen::Isometry3d HeadAt(double x, double y, double z, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}
const Eigen::Vector3d kEye_R(10, 1.08, 1.5);

TEST(HeadView, BoxCentreProjectsWhereThePinholeModelSays) {
  const HeadViewConfig c = TurnedSite(0);
  // 0.5 m right, 0.3 m below and 3 m ahead of the eye (facing +y in W', right is +x).
  const Eigen::Vector3d p_C(0.5, 0.3, 3.0);
  const Eigen::Vector3d centre = kEye_R + Eigen::Vector3d(p_C.x(), p_C.z(), -p_C.y());
  remote::Scene scene;
  scene.objects.push_back(CubeObject("box", centre, 0.2));
  HeadView view(c, scene, remote::RemoteRobotModel());
  const Eigen::Isometry3d X_RC = CameraPose(c, HeadAt(1, 0, 1.6, 0));
  EXPECT_LT((X_RC.translation() - kEye_R).norm(), 1e-9);
  const cv::Mat mask = RedMask(view.Render(X_RC, nullptr));
  ASSERT_GT(cv::countNonZero(mask), 500);
  const cv::Moments mo = cv::moments(mask, true);
  const double fx = 640.0;  // 1280 / 2 / tan(45 deg)
  const double u = fx * p_C.x() / p_C.z() + 640, v = fx * p_C.y() / p_C.z() + 512;  // 746.7, 576
  EXPECT_NEAR(mo.m10 / mo.m00 + 0.5, u, 3.0);
  EXPECT_NEAR(mo.m01 / mo.m00 + 0.5, v, 3.0);
  // The silhouette spans the projections of the cube's eight corners.
  double u_lo = 1e9, u_hi = -1e9, v_lo = 1e9, v_hi = -1e9;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d k = p_C + 0.1 * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
    u_lo = std::min(u_lo, fx * k.x() / k.z() + 640);
    u_hi = std::max(u_hi, fx * k.x() / k.z() + 640);
    v_lo = std::min(v_lo, fx * k.y() / k.z() + 512);
    v_hi = std::max(v_hi, fx * k.y() / k.z() + 512);
  }
  const cv::Rect r = cv::boundingRect(mask);
  EXPECT_NEAR(r.x, u_lo, 1.5);
  EXPECT_NEAR(r.x + r.width, u_hi, 1.5);
  EXPECT_NEAR(r.y, v_lo, 1.5);
  EXPECT_NEAR(r.y + r.height, v_hi, 1.5);
}

TEST(HeadView, GazePitchLooksDownSoAnObjectAtEyeHeightAppearsHigher) {
  const HeadViewConfig c = TurnedSite(30);
  remote::Scene scene;
  scene.objects.push_back(CubeObject("box", kEye_R + Eigen::Vector3d(0, 3, 0), 0.1));
  HeadView view(c, scene, remote::RemoteRobotModel());
  const cv::Mat mask = RedMask(view.Render(CameraPose(c, HeadAt(1, 0, 1.6, 0)), nullptr));
  ASSERT_GT(cv::countNonZero(mask), 100);
  const cv::Moments mo = cv::moments(mask, true);
  EXPECT_NEAR(mo.m10 / mo.m00 + 0.5, 640, 3.0);
  EXPECT_NEAR(mo.m01 / mo.m00 + 0.5, 512 - 640 * std::tan(M_PI / 6), 4.0);  // 142.5
}

TEST(HeadView, EyeHeightReplacesTheTrackedHeight) {
  HeadViewConfig c = TurnedSite(0);
  c.eye_height_m = 1.2;
  EXPECT_NEAR(CameraPose(c, HeadAt(1, 0, 1.6, 0)).translation().z(), 1.2, 1e-12);
}

TEST(HeadView, NearerObjectsHideFartherOnesWhateverTheDrawingOrder) {
  const HeadViewConfig c = TurnedSite(0);
  const Eigen::Isometry3d X_RC = CameraPose(c, HeadAt(1, 0, 1.6, 0));
  for (bool plate_first : {false, true}) {
    for (double plate_distance : {2.0, 5.0}) {
      remote::Scene scene;
      const remote::SceneObject box = CubeObject("box", kEye_R + Eigen::Vector3d(0, 3, 0), 0.3);
      const remote::SceneObject plate = CubeObject("plate", kEye_R + Eigen::Vector3d(0, plate_distance, 0), 1.0);
      scene.objects = plate_first ? std::vector{plate, box} : std::vector{box, plate};
      HeadView view(c, scene, remote::RemoteRobotModel());
      const cv::Vec3b centre = view.Render(X_RC, nullptr).at<cv::Vec3b>(512, 640);
      if (plate_distance < 3) {
        EXPECT_GT(centre[1], 30) << "the plate in front must hide the box";
        EXPECT_LT(centre[2], 8);
      } else {
        EXPECT_GT(centre[2], 30) << "the box in front must hide the plate";
        EXPECT_LT(centre[1], 8);
      }
    }
  }
}

TEST(HeadView, TheRoomIsNotBlankShowsTheRobotAndTheSamePoseGivesTheSameImage) {
  const HeadViewConfig c = LoadHeadViewConfig(ConfigNode::LoadFile(DefaultHeadViewConfigFile()));
  HeadView view(c);
  // The operator at the demo's start S (-1.75, -1.95) facing north, the robot in front of him.
  const Eigen::Isometry3d X_RC = CameraPose(c, HeadAt(-1.75, -1.95, 1.70, M_PI / 2));
  const remote_state_t state = HomeState(-1.75, -0.86, -M_PI / 2);
  const cv::Mat first = view.Render(X_RC, &state).clone();
  cv::Scalar mean, stddev;
  cv::meanStdDev(first, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "a blank or flat image";
  cv::Mat grey;
  cv::cvtColor(first, grey, cv::COLOR_BGR2GRAY);
  double lo = 0, hi = 0;
  cv::minMaxLoc(grey, &lo, &hi);
  EXPECT_GT(hi - lo, 100);
  const cv::Mat second = view.Render(X_RC, &state).clone();
  EXPECT_EQ(cv::norm(first, second, cv::NORM_INF), 0.0) << "the same pose must give the same image";
  const cv::Mat without_robot = view.Render(X_RC, nullptr).clone();
  cv::Mat diff;
  cv::absdiff(first, without_robot, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(diff > 20), 20000) << "the robot in front of the operator must show";
}

TEST(HeadView, RobotPartsFollowTheMeasuredBaseAndJoints) {
  const remote::RemoteRobotModel model;
  remote_state_t state = HomeState(1.0, 2.0, M_PI / 2);
  const std::vector<RobotPart> parts = RobotParts(model, state);
  ASSERT_EQ(parts.size(), 3u + 2u * 5u);
  EXPECT_EQ(parts.front().name, "chassis");
  // Chassis centre over the base, half-way up; its long side turned with the base.
  EXPECT_NEAR(parts.front().X_RM(0, 3), 1.0, 1e-12);
  EXPECT_NEAR(parts.front().X_RM(1, 3), 2.0, 1e-12);
  EXPECT_NEAR(parts.front().X_RM(2, 3), 0.5 * (model.base_top + model.base_clearance), 1e-12);
  // Hands: spheres at the hand points REMOTE_STATE reports (HomeState fills them from the model).
  for (const RobotPart& p : parts) {
    if (p.name == "hand_left") {
      EXPECT_TRUE(p.sphere);
      EXPECT_NEAR((p.X_RM.topRightCorner<3, 1>() - Eigen::Vector3d(state.p_WH_left[0], state.p_WH_left[1], state.p_WH_left[2])).norm(), 0, 1e-9);
      EXPECT_NEAR(p.X_RM(0, 0), model.hand_radius, 1e-12);
    }
  }
  // Joint q2 turns link 2 about the carriage: with q2 + pi/2 its centre moves accordingly.
  state.q_left[1] += M_PI / 2;
  const std::vector<RobotPart> turned = RobotParts(model, state);
  EXPECT_GT((turned[4].X_RM.topRightCorner<3, 1>() - parts[4].X_RM.topRightCorner<3, 1>()).norm(), 0.1);
}

TEST(HeadView, HeadPoseTakesOnlyAFreshValidHeadBody) {
  tracking_bodies_t m{};
  tracking_body_t torso{};
  torso.role = "operator_torso";
  torso.quat_WB[0] = 1;
  tracking_body_t head = torso;
  head.role = "operator_head";
  head.p_WB[0] = 0.5;
  head.p_WB[2] = 1.7;
  m.bodies = {torso};
  EXPECT_FALSE(HeadPose(m));
  m.bodies = {torso, head};
  ASSERT_TRUE(HeadPose(m));
  EXPECT_NEAR(HeadPose(m)->translation().z(), 1.7, 1e-12);
  m.bodies[1].stale = true;
  EXPECT_FALSE(HeadPose(m));
  m.bodies[1] = head;
  m.bodies[1].quat_WB[0] = 0.5;  // not a unit quaternion
  EXPECT_FALSE(HeadPose(m));
  m.bodies[1] = head;
  m.bodies[1].p_WB[1] = NAN;
  EXPECT_FALSE(HeadPose(m));
}

TEST(HeadViewConfig, TheSiteOffsetComesFromTheTeleopConfigAndUnknownKeysAreNamed) {
  const HeadViewConfig c = LoadHeadViewConfig(ConfigNode::LoadFile(DefaultHeadViewConfigFile()));
  EXPECT_EQ(c.camera.width, 1280);
  EXPECT_EQ(c.camera.height, 1024);
  EXPECT_DOUBLE_EQ(c.rate_hz, 30);
  EXPECT_TRUE(c.X_RW.isApprox(Eigen::Isometry3d::Identity()));  // loopback: the rooms coincide
  try {
    const std::string dir = std::filesystem::path(DefaultHeadViewConfigFile()).parent_path().string();
    LoadHeadViewConfig(ConfigNode::LoadString("remote_sim_config: " + dir + "/remote_sim.yaml\nteleop_config: " +
                                              dir + "/teleop_arm.yaml\neye: {gaze_pich_deg: 10}\n"));
    FAIL() << "an unknown key must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gaze_pich_deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tp::hmd
