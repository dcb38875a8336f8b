#pragma once
// OpenCV drawing shared by the report's PNGs and the live view: the room seen from above (W, origin at
// the room centre, x east to the right, y north up), the system in it, time plots and the
// manipulability map of one arm (Fig. 8).
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tools/report/metrics.hpp"
#include "common/kinematics/vishard7.hpp"
#include "tools/report/session.hpp"

namespace tp::report {

// BGR colours, the same in every picture.
namespace color {
inline const cv::Scalar kPath(150, 150, 150);
inline const cv::Scalar kOperator(200, 90, 20);      // blue
inline const cv::Scalar kPlatform(20, 130, 240);     // orange
inline const cv::Scalar kRemoteBase(40, 160, 40);    // green
inline const cv::Scalar kLeft(200, 60, 160);         // violet: left arm / handle
inline const cv::Scalar kRight(40, 40, 210);         // red: right arm / handle
inline const cv::Scalar kBox(30, 90, 140);           // brown
inline const cv::Scalar kTarget(120, 120, 120);
inline const cv::Scalar kText(30, 30, 30);
inline const cv::Scalar kGrid(225, 225, 225);
}  // namespace color

// Metres in W <-> pixels of a room image.
struct RoomView {
  double size_x_m = 5.0, size_y_m = 5.0;  // room, centred on W's origin
  double px_per_m = 150.0;
  // The bottom margin holds the x tick labels, the axis label and, below them, the footer line.
  int margin_left_px = 60, margin_bottom_px = 72, margin_top_px = 44, margin_right_px = 20;
  cv::Size size() const;
  cv::Point ToPixel(const Eigen::Vector2d& p_W) const;
  int Pixels(double metres) const;
};

// One line of text of a picture: baseline origin, scale (Hershey simplex), horizontal alignment.
struct Label {
  enum class Align { kLeft, kCentre, kRight };
  std::string text;
  cv::Point org;
  double scale = 0.5;
  Align align = Align::kLeft;
  int thickness = 1;
  cv::Rect Box() const;  // the pixels the text covers
};

// The labels of a room image: tick labels, axis labels, the title.
std::vector<Label> RoomLabels(const RoomView& view, const std::string& title);
// The footer line under the room, below the x axis label.
Label FooterLabel(const RoomView& view, const std::string& footer);

// A blank room: white, 0.5 m grid, labelled 1 m ticks, the room's walls, a title.
cv::Mat NewRoomImage(const RoomView& view, const std::string& title);

void DrawPolyline(cv::Mat& img, const RoomView& view, const std::vector<Eigen::Vector2d>& points_W,
                  const cv::Scalar& colour, int thickness, bool dashed = false);

// What a top-down picture shows at one instant, plus trails of the past.
struct SceneState {
  std::optional<TorsoSample> torso;
  std::optional<PlatformSample> platform;
  std::optional<TargetSample> target;
  std::array<std::optional<HandleSample>, 2> handle;
  std::optional<RemoteSample> remote;
  std::vector<Eigen::Vector2d> path;            // scenario path in W
  std::vector<Eigen::Vector2d> operator_trail;  // torso, W
  std::vector<Eigen::Vector2d> platform_trail;
  std::vector<Eigen::Vector2d> remote_trail;    // remote base, W' = W
};

struct SceneStyle {
  ArmWorkspace workspace = WorkspaceFromModel(Vishard7Model{});
  // Opacity of the poses (operator, platform with workspaces, target, remote base and hands, box),
  // which are drawn under the path and the trails: below 1 the path stays readable beneath them.
  double pose_opacity = 1.0;
  double r_opt_m = 0.42;
  double platform_length_m = 0.9, platform_width_m = 0.7;
  std::string box_name = "box";
  std::string footer;  // one line of text under the room ("" for none)
};

// Draws the poses (operator, platform with both arms' workspaces, handles, remote base and hands,
// the box; blended with style.pose_opacity), then the path and the trails over them, a legend and
// the footer.
void DrawScene(cv::Mat& img, const RoomView& view, const SceneState& scene, const SceneStyle& style);

// Where DrawScene puts a legend of `size`: the corner of the room (top left, top right, bottom
// left, bottom right, in this order of preference) that covers, or comes within 12 px of, the
// fewest points of the path and the trails.
cv::Rect LegendBox(const RoomView& view, const SceneState& scene, cv::Size size);

// Fig. 14 style: one room panel per run, side by side.
struct TrajectoryPanel {
  std::string title;
  SceneState scene;
};
cv::Mat RenderTrajectory(const std::vector<TrajectoryPanel>& panels, const RoomView& view,
                         const SceneStyle& style);

// Line plot with axes, ticks, labels and a legend.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  cv::Scalar colour;
  bool dashed = false;
};
struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  cv::Size size{1000, 380};
  std::optional<std::pair<double, double>> y_range;  // default: from the data, including 0
};
cv::Mat RenderPlot(const PlotSpec& spec);

// Fig. 8 style: colour map of the manipulability (eq. 12-16) over the arm base's x-y plane wherever
// the q3 limits let the SCARA reach, with the r_opt circle (dashed) and the workspace used for the
// workspace-limit metric (dotted half annulus).
cv::Mat RenderManipulabilityMap(const Vishard7Model& model, const ArmWorkspace& workspace, int plot_px = 560);

// Round tick positions covering [lo, hi] (at most about max_ticks of them).
std::vector<double> NiceTicks(double lo, double hi, int max_ticks);

// Stacks images top to bottom (widths padded with white).
cv::Mat StackVertically(const std::vector<cv::Mat>& images);

}  // namespace tp::report
