#include <gtest/gtest.h>

#include <cstdlib>

#include "common/runtime/node.hpp"
#include "tools/report/live.hpp"
#include "tools/report/pictures.hpp"
#include "tools/report/test/pixels.hpp"
#include "tools/report/test/synthetic_log.hpp"

namespace tp::report {
namespace {
using testing::CountColour;


TEST(LiveView, DrawsTheLatestMessagesAndTheTrails) {
  MemoryBus bus;
  const ReportConfig config;
  ScenarioPath scenario;
  scenario.path = {{-2, -2}, {2, -2}};
  LiveView view(bus, config, scenario);
  Publisher<tracking_operator_t> torso(bus, channels::kTrackingOperator);
  Publisher<platform_state_t> platform(bus, channels::kPlatformState);
  Publisher<haptic_state_t> left(bus, channels::HapticState("LEFT"));
  Publisher<remote_state_t> remote(bus, channels::kRemoteState);
  for (int i = 0; i <= 100; ++i) {  // walk from (-1, 1) to (1, 1)
    auto m = testing::Torso(0, Eigen::Vector2d(-1.0 + 0.02 * i, 1.0), 0.0);
    torso.Publish(m);
  }
  auto p = testing::Platform(0, 0.5, -0.5, 0.0, 0.3, 0.0);
  platform.Publish(p);
  auto h = testing::Handle(0, haptic_state_t::LEFT, {0.42, 0, 0}, {0.9, -0.75, 1.0}, 0.3);
  left.Publish(h);
  auto r = testing::Remote(0, {0.9, -0.75, 1.0}, {0.9, -0.25, 1.0}, true, {1.5, 1.5, 0.8});
  remote.Publish(r);
  bus.HandleAll();

  const SceneState s = view.Snapshot();
  ASSERT_TRUE(s.torso);
  EXPECT_NEAR(s.torso->p_WT.x(), 1.0, 1e-12);
  EXPECT_EQ(s.operator_trail.size(), 101u);  // 2 cm steps, all kept
  ASSERT_TRUE(s.platform);
  ASSERT_TRUE(s.handle[kLeft]);
  EXPECT_FALSE(s.handle[kRight]);

  const cv::Mat img = view.Render();
  const RoomView v = MakeRoomView(config);
  EXPECT_EQ(img.rows, v.size().height);
  EXPECT_GT(img.cols, v.size().width);  // room plus the status column
  EXPECT_GT(CountColour(img, v.ToPixel({0.0, 1.0}), 2, color::kOperator), 2);  // the trail
  EXPECT_GT(CountColour(img, v.ToPixel({0.9, -0.75}), 3, color::kLeft), 5);    // left handle
  EXPECT_GT(CountColour(img, v.ToPixel({1.5, 1.5}), 4, color::kBox), 20);     // the box
  EXPECT_GT(CountColour(img, v.ToPixel({0.0, -2.0}), 2, color::kPath), 2);    // the path
}

TEST(LiveView, ThePlatformTrailStartsAtItsFirstTrackedPose) {
  MemoryBus bus;
  LiveView view(bus, ReportConfig{}, ScenarioPath{});
  Publisher<platform_state_t> platform(bus, channels::kPlatformState);
  auto origin = testing::Platform(0, 0.0, 0.0, 0.0, 0.0, 0.0);
  origin.tracking_fused = false;  // the estimate before its first tracked pose
  platform.Publish(origin);
  bus.HandleAll();
  for (int k = 0; k <= 10; ++k) {
    auto m = testing::Platform(0, -1.75, -0.86 + 0.02 * k, 0.0, 0.2, 0.0);
    platform.Publish(m);
  }
  bus.HandleAll();
  const SceneState s = view.Snapshot();
  ASSERT_EQ(s.platform_trail.size(), 11u);
  EXPECT_EQ(s.platform_trail.front(), Eigen::Vector2d(-1.75, -0.86));
}

TEST(LiveView, RejectsInvalidMessagesAndCountsThem) {
  MemoryBus bus;
  LiveView view(bus, ReportConfig{}, ScenarioPath{});
  Publisher<tracking_operator_t> torso(bus, channels::kTrackingOperator);
  Publisher<haptic_state_t> right(bus, channels::HapticState("RIGHT"));
  auto bad = testing::Torso(0, Eigen::Vector2d(NAN, 0.0), 0.0);
  torso.Publish(bad);
  auto wrong_side = testing::Handle(0, haptic_state_t::LEFT, {0.42, 0, 0}, {0, 0, 1}, 0.3);
  right.Publish(wrong_side);
  bus.HandleAll();
  EXPECT_EQ(view.rejected(), 2);
  const SceneState s = view.Snapshot();
  EXPECT_FALSE(s.torso);
  EXPECT_FALSE(s.handle[kRight]);
  EXPECT_NO_THROW(view.Render());  // nothing to draw is fine
}

TEST(LiveWindow, FailsWithAClearMessageWithoutADisplay) {
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  ::unsetenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  const std::string saved_wayland = wayland ? wayland : "";
  ::unsetenv("WAYLAND_DISPLAY");
  std::string why;
  EXPECT_FALSE(DisplayAvailable(&why));
  EXPECT_NE(why.find("DISPLAY"), std::string::npos);
  MemoryBus bus;
  LiveView view(bus, ReportConfig{}, ScenarioPath{});
  try {
    RunLiveWindow(view, 20, 0.1);
    ADD_FAILURE() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("DISPLAY"), std::string::npos);
  }
  if (!saved.empty()) ::setenv("DISPLAY", saved.c_str(), 1);
  if (!saved_wayland.empty()) ::setenv("WAYLAND_DISPLAY", saved_wayland.c_str(), 1);
}

}  // namespace
}  // namespace tp::report
