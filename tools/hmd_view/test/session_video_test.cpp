// head_view.mp4 of a short synthetic session, read back with an outside decoder (OpenCV's
// VideoCapture, FFmpeg's demuxer and decoder).
#include "tools/hmd_view/session_video.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/runtime/node.hpp"
#include "tools/hmd_view/test/view_test_util.hpp"
#include "tools/report/test/synthetic_log.hpp"
#include "tp/tracking_bodies_t.hpp"

namespace tp::hmd {
namespace {

namespace fs = std::filesystem;
using report::testing::LogWriter;
using report::testing::Utime;

constexpr double kDuration_s = 2.0;
constexpr double kWalkStart_s = 0.8;

// The head at 1.7 m walking +x at 0.5 m/s from (-1, 0) after standing until kWalkStart_s.
tracking_bodies_t Bodies(double t, int64_t seq) {
  tracking_bodies_t m{};
  m.utime = Utime(t);
  m.seq = seq;
  tracking_body_t head{};
  head.role = "operator_head";
  head.quality = 1;
  head.p_WB[0] = -1.0 + 0.5 * std::max(0.0, t - kWalkStart_s);
  head.p_WB[2] = 1.7;
  head.quat_WB[0] = 1;
  m.bodies = {head};
  m.num_bodies = 1;
  return m;
}

// A 2 s session: TRACKING_BODIES at 60 Hz, REMOTE_STATE (robot 1 m ahead of the head) at 100 Hz,
// one truncated REMOTE_STATE; the first event at 0, the last at kDuration_s.
void WriteWalk(const std::string& path) {
  LogWriter log(path);
  int64_t seq = 0;
  for (int i = 0; i <= 200; ++i) {
    const double t = i * 0.01;
    if (i % 5 == 0) log.Write(channels::kTrackingBodies, Bodies(t * 1.0, seq++), Utime(t));
    remote_state_t s = testing::HomeState(-1.0 + 0.5 * std::max(0.0, t - kWalkStart_s) + 1.0, 0, M_PI);
    s.utime = Utime(t);
    s.seq = i;
    log.Write(channels::kRemoteState, s, Utime(t) + 1);
    if (i == 50) log.WriteRaw(channels::kRemoteState, {1, 2, 3}, Utime(t) + 2);
  }
  log.Write(channels::kTrackingBodies, Bodies(kDuration_s, seq++), Utime(kDuration_s));
}

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

TEST(SessionVideo, HasDurationTimesRateFramesThatChangeAsTheOperatorWalks) {
  const fs::path dir = fs::temp_directory_path() / ("tp_hmd_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  WriteWalk((dir / "log.lcm").string());
  const HeadViewConfig config = LoadHeadViewConfig(ConfigNode::LoadFile(DefaultHeadViewConfigFile()));
  HeadView view(config);
  const std::string mp4 = (dir / "head_view.mp4").string(), png = (dir / "head_view.png").string();
  const SessionVideo v = RenderSessionVideo(view, dir.string(), mp4, png);
  EXPECT_NEAR(v.duration_s, kDuration_s, 1e-5);
  EXPECT_EQ(v.rejected, 1);
  EXPECT_EQ(v.frames_without_head, 0);
  EXPECT_EQ(v.remote_states, 201);

  cv::VideoCapture in(mp4, cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened()) << mp4;
  std::vector<cv::Mat> frames;
  for (cv::Mat f; in.read(f);) frames.push_back(f.clone());
  EXPECT_NEAR(static_cast<double>(frames.size()), kDuration_s * 30, 1.0);
  EXPECT_EQ(static_cast<int64_t>(frames.size()), v.frames);
  ASSERT_GE(frames.size(), 55u);
  EXPECT_EQ(frames[0].cols, 1280);
  EXPECT_EQ(frames[0].rows, 1024);
  EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), 30.0, 0.01);

  // Standing (frames 1-20 are before 0.8 s): the frames stay the same but for coding noise;
  // walking, each 0.33 s step of the head changes the picture.
  const double still = MeanAbsDiff(frames[1], frames[20]);  // frame 0 has no REMOTE_STATE yet
  const double walked = MeanAbsDiff(frames[30], frames[40]);
  EXPECT_LT(still, 1.0);
  EXPECT_GT(walked, 4.0 * still + 1.0) << "still " << still << ", walked " << walked;
  EXPECT_GT(MeanAbsDiff(frames[40], frames[55]), 4.0 * still + 1.0);

  const cv::Mat picture = cv::imread(png);
  ASSERT_FALSE(picture.empty());
  EXPECT_EQ(picture.cols, 1280);
  fs::remove_all(dir);
}

TEST(SessionVideo, ALogWithoutAHeadPoseIsRefusedWithTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("tp_hmd_nohead_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    LogWriter log((dir / "log.lcm").string());
    log.Write(channels::kRemoteState, testing::HomeState(0, 0, 0), Utime(0));
    log.Write(channels::kRemoteState, testing::HomeState(0, 0, 0), Utime(0.1));
  }
  HeadViewConfig config = LoadHeadViewConfig(ConfigNode::LoadFile(DefaultHeadViewConfigFile()));
  config.camera.width = 320;
  config.camera.height = 256;
  HeadView view(config);
  try {
    RenderSessionVideo(view, dir.string(), (dir / "v.mp4").string());
    FAIL() << "no head pose: must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("operator_head"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tp::hmd
