#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/report/draw.hpp"
#include "tools/report/pictures.hpp"
#include "tools/report/test/pixels.hpp"
#include "tools/report/test/synthetic_log.hpp"

namespace tp::report {
namespace {
using testing::CountColour;
using testing::NonWhiteShare;
namespace fs = std::filesystem;



TEST(NiceTicks, AreRoundAndCoverTheRange) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const auto t = NiceTicks(-0.77, 0.77, 8);
  ASSERT_GE(t.size(), 5u);
  for (double x : t) EXPECT_NEAR(std::round(x / 0.2) * 0.2, x, 1e-9);
  EXPECT_TRUE(NiceTicks(1, 1, 5).empty());
  EXPECT_TRUE(NiceTicks(0, NAN, 5).empty());
}

TEST(RoomView, MapsTheRoomCentreAndCornersWithXEastAndYNorth) {
  const RoomView v;
  const cv::Point c = v.ToPixel({0, 0}), ne = v.ToPixel({2.5, 2.5}), sw = v.ToPixel({-2.5, -2.5});
  EXPECT_EQ(ne.x - c.x, v.Pixels(2.5));
  EXPECT_EQ(c.y - ne.y, v.Pixels(2.5));  // north is up
  EXPECT_EQ(sw.x, v.margin_left_px);
  EXPECT_EQ(sw.y, v.size().height - v.margin_bottom_px);
}

TEST(DrawScene, DrawsTheOperatorAndPlatformWhereTheyAre) {
  const RoomView v;
  cv::Mat img = NewRoomImage(v, "test");
  SceneState s;
  s.torso = TorsoSample{0, Eigen::Vector3d(1.0, 1.5, 1.2), 0.0};
  s.platform = PlatformSample{0, -1.0, -1.0, 0.0, 0, 0};
  DrawScene(img, v, s, SceneStyle{});
  // The torso circle (radius 0.18 m) passes through (1.18, 1.5); the platform outline through
  // (-1 + 0.45, -1).
  EXPECT_GT(CountColour(img, v.ToPixel({1.18, 1.5}), 3, color::kOperator), 3);
  EXPECT_GT(CountColour(img, v.ToPixel({-0.55, -1.0}), 3, color::kPlatform), 3);
  EXPECT_EQ(CountColour(img, v.ToPixel({1.18, -1.5}), 3, color::kOperator), 0);
}

TEST(RoomLabels, NoTextOverlapsAnotherAndAllIsInsideTheImage) {
  const RoomView v = MakeRoomView(ReportConfig{});
  std::vector<Label> labels = RoomLabels(v, "manipulability: paper_path, 21.20 m in 74.0 s (0.286 m/s)");
  // The live view's status line, as long as it gets.
  labels.push_back(FooterLabel(v, "platform -0.00 m/s   manipulability L 0.000  R 0.000 m/s"));
  const cv::Rect image(cv::Point(0, 0), v.size());
  for (size_t i = 0; i < labels.size(); ++i) {
    const cv::Rect a = labels[i].Box();
    EXPECT_EQ(a & image, a) << labels[i].text << " leaves the image";
    for (size_t j = i + 1; j < labels.size(); ++j)
      EXPECT_TRUE((a & labels[j].Box()).empty()) << "'" << labels[i].text << "' overlaps '" << labels[j].text << "'";
  }
}

TEST(LegendBox, TakesTheCornerTheTrailsLeaveFree) {
  const RoomView v;
  SceneState s;
  const cv::Size size(250, 150);
  const cv::Rect top_left = LegendBox(v, s, size);  // nothing drawn: the first choice
  EXPECT_EQ(top_left.tl(), v.ToPixel({-2.5, 2.5}) + cv::Point(6, 6));
  // A trail through the top-left and top-right corners: the legend goes to the bottom left.
  for (int k = 0; k <= 500; ++k) s.operator_trail.emplace_back(-2.4 + 0.0096 * k, 2.3);
  const cv::Rect box = LegendBox(v, s, size);
  EXPECT_EQ(box.tl(), cv::Point(top_left.x, v.ToPixel({0, -2.5}).y - 6 - size.height));
  for (const auto& p : s.operator_trail) EXPECT_FALSE(box.contains(v.ToPixel(p)));
}

TEST(DrawScene, ThePathStaysVisibleUnderTheFinalPoses) {
  const RoomView v;
  cv::Mat img = NewRoomImage(v, "test");
  SceneState s;
  s.path = {{-1.0, 0.0}, {1.0, 0.0}};
  s.platform = PlatformSample{0, 0.0, 0.0, 0.0, 0, 0};
  RemoteSample remote;
  remote.objects.push_back(ObjectPose{"box", Eigen::Vector3d(0.5, 0.0, 0.8), 0.0});
  s.remote = remote;
  SceneStyle style;
  style.pose_opacity = 0.55;
  DrawScene(img, v, s, style);
  // The path's centre line crosses the box (0.3 m square at x = 0.5) and the footprint.
  EXPECT_GT(CountColour(img, v.ToPixel({0.5, 0.0}), 2, color::kPath, 10), 2);
  // The box is there, blended: neither its own colour nor white.
  const cv::Vec3b box = img.at<cv::Vec3b>(v.ToPixel({0.5, 0.1}));
  EXPECT_LT(box[0], 200);
  EXPECT_GT(box[0], color::kBox[0] + 10);
}

TEST(FinalScene, ThePlatformTrailStartsAtItsFirstTrackedPoseNotAtTheOrigin) {
  // The estimate sits at W's origin until its first tracked pose (-1.75, -0.86), then moves +y.
  Session s;
  s.platform.push_back(PlatformSample{0.0, 0.0, 0.0, 0.0, 0, 0, false});
  s.platform.push_back(PlatformSample{0.1, 0.0, 0.0, 0.0, 0, 0, false});
  for (int k = 0; k <= 50; ++k)
    s.platform.push_back(PlatformSample{0.2 + 0.1 * k, -1.75, -0.86 + 0.02 * k, -M_PI / 2, 0, 0.2, true});
  const Session active = ActivePart(s);
  RunMetrics m;
  const SceneState scene = FinalScene(RunInput{&active, &m, nullptr});
  ASSERT_FALSE(scene.platform_trail.empty());
  EXPECT_NEAR((scene.platform_trail.front() - Eigen::Vector2d(-1.75, -0.86)).norm(), 0.0, 1e-12);
  for (const auto& p : scene.platform_trail) EXPECT_NEAR(p.x(), -1.75, 1e-12);  // no point off the line
  EXPECT_NEAR(ComputeRun(s, ReportConfig{}, nullptr).platform_distance_m, 1.0, 0.01);  // no 1.9 m jump
  // Odometry only (never fused): every sample is a pose.
  for (auto& p : s.platform) p.fused = false;
  EXPECT_EQ(FromFirstFix(s.platform).size(), s.platform.size());
}

TEST(RenderPlot, HasTheRequestedSizeAndDrawsTheSeries) {
  PlotSpec spec;
  spec.title = "t";
  spec.size = cv::Size(640, 300);
  PlotSeries s;
  s.colour = color::kRight;
  for (int i = 0; i <= 100; ++i) s.x.push_back(i * 0.1), s.y.push_back(0.3);
  spec.series.push_back(s);
  spec.y_range = std::make_pair(0.0, 0.6);
  const cv::Mat img = RenderPlot(spec);
  EXPECT_EQ(img.size(), cv::Size(640, 300));
  // y = 0.3 is half-way up the plot area (top 40, bottom 55 px): row 40 + (300 - 95) / 2.
  const int row = 40 + (300 - 95) / 2;
  EXPECT_GT(CountColour(img, {320, row}, 2, color::kRight), 3);
}

TEST(RenderManipulabilityMap, IsBrightestOnTheROptCircle) {
  const Vishard7Model m;
  const int n = 400;
  const cv::Mat img = RenderManipulabilityMap(m, WorkspaceFromModel(m), n);
  EXPECT_EQ(img.cols, 70 + n + 150);
  EXPECT_EQ(img.rows, 50 + n + 75);
  // Map pixel of a point (x, y) in N; VIRIDIS runs dark blue (low) to yellow (high): compare green+red.
  const double e = 1.1 * (m.l2 + m.l3);
  auto at = [&](double x, double y) {
    const cv::Vec3b p = img.at<cv::Vec3b>(50 + cvRound((e - y) / (2 * e) * n), 70 + cvRound((x + e) / (2 * e) * n));
    return p[1] + p[2];
  };
  const double r_opt = ComputeManipulabilityOptimum(m).r_opt;
  EXPECT_GT(at(0.0, r_opt + 0.03), at(0.0, 0.15));
  EXPECT_GT(at(-r_opt - 0.03, 0.0), at(-0.66, 0.0));
  // Same radius, other direction: same colour (the measure depends on q3 only).
  EXPECT_NEAR(at(0.3, 0.0), at(0.0, -0.3), 12);
  // Beyond what the q3 limits reach: the light grey of "unreachable".
  const cv::Vec3b out = img.at<cv::Vec3b>(50 + 2, 70 + 2);
  EXPECT_EQ(out, cv::Vec3b(235, 235, 235));
}

TEST(Pictures, AreWrittenWithTheExpectedSizeAndAreNotBlank) {
  const fs::path dir = fs::temp_directory_path() / ("tp_report_pictures_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  testing::WriteReferenceSession((dir / "log.lcm").string());
  const Session s = LoadSession(dir.string());
  const ReportConfig config;
  ScenarioPath scenario;
  scenario.path = {{-1, 0}, {0, 0.5}, {1, 0}};
  const RunMetrics m = ComputeRun(s, config, &scenario);
  const std::vector<RunInput> one{{&s, &m, &scenario}};
  const auto files = WritePictures(one, config, dir.string());
  ASSERT_EQ(files.size(), 4u);
  const RoomView v = MakeRoomView(config);
  const cv::Mat traj = cv::imread((dir / "trajectory.png").string());
  EXPECT_EQ(traj.size(), v.size());
  EXPECT_GT(NonWhiteShare(traj), 0.02);
  // The operator's walk from (-1, 0) to (1, 0) is in the picture.
  EXPECT_GT(CountColour(traj, v.ToPixel({0.0, 0.0}), 3, color::kOperator), 3);
  const cv::Mat manip = cv::imread((dir / "manipulability.png").string());
  EXPECT_EQ(manip.size(), cv::Size(1000, 380));
  EXPECT_GT(CountColour(manip, {500, 190}, 200, color::kLeft), 100);
  EXPECT_GT(CountColour(manip, {500, 190}, 200, color::kRight), 100);
  const cv::Mat map = cv::imread((dir / "manipulability_map.png").string());
  EXPECT_EQ(map.size(), cv::Size(70 + 560 + 150, 50 + 560 + 75));
  cv::Scalar mean, stddev;
  cv::meanStdDev(map, mean, stddev);
  EXPECT_GT(stddev[0], 30.0);

  // Two runs: panels side by side (Fig. 14 a/b), plots stacked.
  const std::vector<RunInput> two{{&s, &m, &scenario}, {&s, &m, &scenario}};
  EXPECT_EQ(TrajectoryPicture(two, config).cols, 2 * v.size().width);
  EXPECT_EQ(ManipulabilityPicture(two).rows, 2 * 380);

  // Passivity: per run two rows (left, right arm) of two plots; the left arm's dissipated
  // energies (blue: operator side, green: remote side) are drawn.
  const cv::Mat passivity = cv::imread((dir / "passivity.png").string());
  EXPECT_EQ(passivity.size(), cv::Size(2 * 760, 2 * 330));
  EXPECT_GT(CountColour(passivity(cv::Rect(760, 0, 760, 330)), {380, 165}, 300, color::kOperator), 400);
  EXPECT_GT(CountColour(passivity(cv::Rect(760, 0, 760, 330)), {380, 165}, 300, color::kRemoteBase), 400);
  EXPECT_EQ(PassivityPicture(two).rows, 4 * 330);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tp::report
