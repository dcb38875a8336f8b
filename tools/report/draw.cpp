#include "tools/report/draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <opencv2/imgproc.hpp>
#include <Eigen/Geometry>

namespace tp::report {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);

using Align = Label::Align;

// The left end of a label's baseline.
cv::Point BaselineStart(const Label& l) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(l.text, kFont, l.scale, l.thickness, &base);
  cv::Point org = l.org;
  if (l.align == Align::kCentre) org.x -= sz.width / 2;
  if (l.align == Align::kRight) org.x -= sz.width;
  return org;
}

void Draw(cv::Mat& img, const Label& l, const cv::Scalar& colour = color::kText) {
  cv::putText(img, l.text, BaselineStart(l), kFont, l.scale, colour, l.thickness, cv::LINE_AA);
}

// Text with its baseline at org.y; aligned horizontally around org.x.
void Text(cv::Mat& img, const std::string& s, cv::Point org, double scale = 0.5,
          const cv::Scalar& colour = color::kText, Align align = Align::kLeft, int thickness = 1) {
  Draw(img, Label{s, org, scale, align, thickness}, colour);
}

std::string Format(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // avoid "-0.0"
    bool zero = true;
    for (char c : s) zero = zero && (c == '-' || c == '0' || c == '.');
    if (zero) s.erase(0, 1);
  }
  return s;
}

int TickDecimals(const std::vector<double>& ticks) {
  if (ticks.size() < 2) return 2;
  const double step = std::fabs(ticks[1] - ticks[0]);
  return std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
}

// Dashed polyline in pixel coordinates.
void DashedPolyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour,
                    int thickness, double dash_px = 10, double gap_px = 7) {
  double phase = 0;  // distance travelled within the current dash+gap period
  const double period = dash_px + gap_px;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const cv::Point2d a = pts[i], b = pts[i + 1];
    const double len = cv::norm(b - a);
    if (len <= 0) continue;
    double s = 0;
    while (s < len) {
      const double in_period = std::fmod(phase + s, period);
      const bool on = in_period < dash_px;
      const double step = std::min(len - s, on ? dash_px - in_period : period - in_period);
      if (on) {
        const cv::Point2d p = a + (b - a) * (s / len), q = a + (b - a) * ((s + step) / len);
        cv::line(img, cv::Point(cvRound(p.x), cvRound(p.y)), cv::Point(cvRound(q.x), cvRound(q.y)), colour,
                 thickness, cv::LINE_AA);
      }
      s += step;
    }
    phase = std::fmod(phase + len, period);
  }
}

void Polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour, int thickness,
              bool dashed, bool closed = false) {
  if (pts.size() < 2) return;
  std::vector<cv::Point2d> p = pts;
  if (closed) p.push_back(pts.front());
  if (dashed) {
    DashedPolyline(img, p, colour, thickness);
    return;
  }
  std::vector<cv::Point> q;
  q.reserve(p.size());
  for (const auto& x : p) q.emplace_back(cvRound(x.x), cvRound(x.y));
  cv::polylines(img, q, false, colour, thickness, cv::LINE_AA);
}

cv::Point2d Px(const RoomView& v, const Eigen::Vector2d& p) {
  const cv::Point q = v.ToPixel(p);
  return cv::Point2d(q.x, q.y);
}

// A rectangle of length x width centred on (x, y), heading psi, with an arrow along its x axis.
void Footprint(cv::Mat& img, const RoomView& v, double x, double y, double psi, double length,
               double width, const cv::Scalar& colour, int thickness, bool dashed) {
  const Eigen::Vector2d c(x, y);
  std::vector<cv::Point2d> corners;
  for (const auto& k : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                        Eigen::Vector2d(1, -1)}) {
    corners.push_back(Px(v, c + Eigen::Rotation2Dd(psi) * Eigen::Vector2d(k.x() * length / 2, k.y() * width / 2)));
  }
  Polyline(img, corners, colour, thickness, dashed, true);
  const cv::Point2d a = Px(v, c), b = Px(v, c + Eigen::Rotation2Dd(psi) * Eigen::Vector2d(length * 0.35, 0));
  if (dashed) {
    DashedPolyline(img, {a, b}, colour, thickness);
  } else {
    cv::arrowedLine(img, cv::Point(cvRound(a.x), cvRound(a.y)), cv::Point(cvRound(b.x), cvRound(b.y)), colour,
                    thickness, cv::LINE_AA, 0, 0.25);
  }
}

using LegendItems = std::vector<std::pair<std::string, cv::Scalar>>;

cv::Size LegendSize(const LegendItems& items) {
  int w = 0;
  for (const auto& it : items) {
    int base = 0;
    w = std::max(w, cv::getTextSize(it.first, kFont, 0.45, 1, &base).width);
  }
  return cv::Size(w + 44, static_cast<int>(items.size()) * 18 + 8);
}

void Legend(cv::Mat& img, cv::Point top_left, const LegendItems& items) {
  if (items.empty()) return;
  const int line_h = 18;
  const cv::Rect box(top_left, LegendSize(items));
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
  for (size_t i = 0; i < items.size(); ++i) {
    const int y = top_left.y + 4 + static_cast<int>(i) * line_h + line_h / 2;
    cv::line(img, {top_left.x + 6, y}, {top_left.x + 30, y}, items[i].second, 3, cv::LINE_AA);
    Text(img, items[i].first, {top_left.x + 36, y + 5}, 0.45);
  }
}

}  // namespace

cv::Size RoomView::size() const {
  return cv::Size(margin_left_px + Pixels(size_x_m) + margin_right_px,
                  margin_top_px + Pixels(size_y_m) + margin_bottom_px);
}

cv::Point RoomView::ToPixel(const Eigen::Vector2d& p) const {
  return cv::Point(margin_left_px + cvRound((p.x() + 0.5 * size_x_m) * px_per_m),
                   margin_top_px + cvRound((0.5 * size_y_m - p.y()) * px_per_m));
}

int RoomView::Pixels(double metres) const { return cvRound(metres * px_per_m); }

cv::Rect Label::Box() const {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, scale, thickness, &base);
  const cv::Point o = BaselineStart(*this);
  return cv::Rect(o.x, o.y - sz.height, sz.width, sz.height + base);
}

std::vector<Label> RoomLabels(const RoomView& v, const std::string& title) {
  std::vector<Label> labels;
  const double hx = 0.5 * v.size_x_m, hy = 0.5 * v.size_y_m;
  for (double x = -std::floor(hx); x <= hx + 1e-9; x += 1.0)
    labels.push_back({Format(x, 0), v.ToPixel({x, -hy}) + cv::Point(0, 22), 0.45, Align::kCentre});
  for (double y = -std::floor(hy); y <= hy + 1e-9; y += 1.0)
    labels.push_back({Format(y, 0), v.ToPixel({-hx, y}) + cv::Point(-10, 5), 0.45, Align::kRight});
  labels.push_back({"x_W [m]", v.ToPixel({0, -hy}) + cv::Point(0, 42), 0.5, Align::kCentre});
  labels.push_back({"y_W [m]", v.ToPixel({-hx, hy}) + cv::Point(-54, -10), 0.5});
  labels.push_back({title, {v.size().width / 2, 28}, 0.6, Align::kCentre});
  return labels;
}

Label FooterLabel(const RoomView& v, const std::string& footer) {
  return Label{footer, {v.margin_left_px, v.size().height - 8}, 0.45};
}

cv::Mat NewRoomImage(const RoomView& v, const std::string& title) {
  cv::Mat img(v.size(), CV_8UC3, kWhite);
  const double hx = 0.5 * v.size_x_m, hy = 0.5 * v.size_y_m;
  for (double x = -std::floor(hx / 0.5) * 0.5; x <= hx + 1e-9; x += 0.5)
    cv::line(img, v.ToPixel({x, -hy}), v.ToPixel({x, hy}), color::kGrid, 1);
  for (double y = -std::floor(hy / 0.5) * 0.5; y <= hy + 1e-9; y += 0.5)
    cv::line(img, v.ToPixel({-hx, y}), v.ToPixel({hx, y}), color::kGrid, 1);
  cv::rectangle(img, v.ToPixel({-hx, hy}), v.ToPixel({hx, -hy}), cv::Scalar(60, 60, 60), 2);
  for (double x = -std::floor(hx); x <= hx + 1e-9; x += 1.0) {
    const cv::Point p = v.ToPixel({x, -hy});
    cv::line(img, p, p + cv::Point(0, 6), kBlack, 1);
  }
  for (double y = -std::floor(hy); y <= hy + 1e-9; y += 1.0) {
    const cv::Point p = v.ToPixel({-hx, y});
    cv::line(img, p, p - cv::Point(6, 0), kBlack, 1);
  }
  for (const Label& l : RoomLabels(v, title)) Draw(img, l);
  return img;
}

void DrawPolyline(cv::Mat& img, const RoomView& v, const std::vector<Eigen::Vector2d>& points,
                  const cv::Scalar& colour, int thickness, bool dashed) {
  std::vector<cv::Point2d> px;
  px.reserve(points.size());
  for (const auto& p : points) px.push_back(Px(v, p));
  Polyline(img, px, colour, thickness, dashed);
}

namespace {

const cv::Scalar& ArmColour(int arm) { return arm == kLeft ? color::kLeft : color::kRight; }

// Half annulus r_min..r_max of one arm's workspace towards +x_N (the operator), the r_opt arc, the
// arm base and a line to its handle.
void DrawArm(cv::Mat& img, const RoomView& v, const PlatformSample& P, const HandleSample& h,
             const cv::Scalar& col, const SceneStyle& style) {
  const Eigen::Vector2d p_WN = Eigen::Vector2d(P.x, P.y) + Eigen::Rotation2Dd(P.psi) * h.p_PN_P.head<2>();
  auto arc = [&](double r) {
    std::vector<cv::Point2d> pts;
    for (int k = 0; k <= 36; ++k) {
      const double th = -M_PI / 2 + M_PI * k / 36;
      pts.push_back(Px(v, p_WN + Eigen::Rotation2Dd(P.psi) * (r * Eigen::Vector2d(std::cos(th), std::sin(th)))));
    }
    return pts;
  };
  std::vector<cv::Point2d> outline = arc(style.workspace.r_max_m), inner = arc(style.workspace.r_min_m);
  outline.insert(outline.end(), inner.rbegin(), inner.rend());
  Polyline(img, outline, col, 1, false, true);
  Polyline(img, arc(style.r_opt_m), col, 1, true);
  cv::circle(img, Px(v, p_WN), 3, col, cv::FILLED, cv::LINE_AA);
  cv::line(img, Px(v, p_WN), Px(v, h.p_WE_W.head<2>()), col, 1, cv::LINE_AA);
}

// The platform (footprint, target) with both arms, and the handles.
void DrawOperatorSide(cv::Mat& img, const RoomView& v, const SceneState& s, const SceneStyle& style) {
  if (s.target) {
    Footprint(img, v, s.target->x, s.target->y, s.target->psi, style.platform_length_m, style.platform_width_m,
              color::kTarget, 1, true);
  }
  if (s.platform) {
    const auto& P = *s.platform;
    Footprint(img, v, P.x, P.y, P.psi, style.platform_length_m, style.platform_width_m, color::kPlatform, 2,
              false);
    for (int arm : {kLeft, kRight})
      if (s.handle[arm]) DrawArm(img, v, P, *s.handle[arm], ArmColour(arm), style);
  }
  for (int arm : {kLeft, kRight})
    if (s.handle[arm]) cv::circle(img, Px(v, s.handle[arm]->p_WE_W.head<2>()), 6, ArmColour(arm), cv::FILLED, cv::LINE_AA);
  if (s.torso) {
    const Eigen::Vector2d p = s.torso->p_WT.head<2>();
    cv::circle(img, Px(v, p), v.Pixels(0.18), color::kOperator, 2, cv::LINE_AA);
    const cv::Point2d a = Px(v, p), b = Px(v, p + Eigen::Rotation2Dd(s.torso->yaw) * Eigen::Vector2d(0.3, 0));
    cv::arrowedLine(img, cv::Point(cvRound(a.x), cvRound(a.y)), cv::Point(cvRound(b.x), cvRound(b.y)),
                    color::kOperator, 2, cv::LINE_AA, 0, 0.3);
  }
}

void DrawBox(cv::Mat& img, const RoomView& v, const ObjectPose& box) {
  std::vector<cv::Point> corners;
  for (const auto& k : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                        Eigen::Vector2d(1, -1)}) {
    const cv::Point2d q = Px(v, box.p.head<2>() + Eigen::Rotation2Dd(box.yaw) * (0.15 * k));
    corners.emplace_back(cvRound(q.x), cvRound(q.y));
  }
  cv::fillConvexPoly(img, corners, color::kBox, cv::LINE_AA);
  char buf[32];
  std::snprintf(buf, sizeof buf, "z=%.2f", box.p.z());
  Text(img, buf, corners[0] + cv::Point(4, 0), 0.4, color::kBox);
}

// The remote base, the remote hands (crosses) and the box.
void DrawRemoteSide(cv::Mat& img, const RoomView& v, const RemoteSample& R, const SceneStyle& style) {
  Footprint(img, v, R.base_x, R.base_y, R.base_psi, style.platform_length_m * 0.8, style.platform_width_m * 0.8,
            color::kRemoteBase, 1, true);
  for (int arm : {kLeft, kRight}) {
    const cv::Point2d h = Px(v, R.p_WH[arm].head<2>());
    cv::drawMarker(img, cv::Point(cvRound(h.x), cvRound(h.y)), ArmColour(arm), cv::MARKER_TILTED_CROSS, 14, 2,
                   cv::LINE_AA);
  }
  if (const ObjectPose* box = FindObject(R, style.box_name)) DrawBox(img, v, *box);
}

// The poses, blended into img with `opacity` (only the pixels they cover change).
void DrawPoses(cv::Mat& img, const RoomView& v, const SceneState& s, const SceneStyle& style) {
  cv::Mat layer = img.clone();
  DrawOperatorSide(layer, v, s, style);
  if (s.remote) DrawRemoteSide(layer, v, *s.remote, style);
  const double a = std::clamp(style.pose_opacity, 0.0, 1.0);
  cv::addWeighted(layer, a, img, 1.0 - a, 0.0, img);
}

// The path with its start S and end E (Fig. 13), and the trails.
void DrawPathAndTrails(cv::Mat& img, const RoomView& v, const SceneState& s) {
  if (!s.path.empty()) {
    DrawPolyline(img, v, s.path, cv::Scalar(215, 215, 215), std::max(3, v.Pixels(0.05)));
    DrawPolyline(img, v, s.path, color::kPath, 1);
    Text(img, "S", v.ToPixel(s.path.front()) + cv::Point(8, -8), 0.6, kBlack, Align::kLeft, 2);
    Text(img, "E", v.ToPixel(s.path.back()) + cv::Point(8, -8), 0.6, kBlack, Align::kLeft, 2);
  }
  DrawPolyline(img, v, s.platform_trail, color::kPlatform, 2);
  DrawPolyline(img, v, s.remote_trail, color::kRemoteBase, 1, true);
  DrawPolyline(img, v, s.operator_trail, color::kOperator, 2);
}

std::vector<std::pair<std::string, cv::Scalar>> SceneLegend(const SceneState& s, const SceneStyle& style) {
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  if (!s.path.empty()) legend.emplace_back("path", color::kPath);
  if (s.remote && FindObject(*s.remote, style.box_name)) legend.emplace_back("box (remote)", color::kBox);
  if (s.torso || !s.operator_trail.empty()) legend.emplace_back("operator (torso)", color::kOperator);
  if (s.platform || !s.platform_trail.empty()) legend.emplace_back("platform P", color::kPlatform);
  if (s.target) legend.emplace_back("platform target", color::kTarget);
  if (s.remote || !s.remote_trail.empty()) legend.emplace_back("remote base B (dashed)", color::kRemoteBase);
  if (s.handle[kLeft] || s.remote) legend.emplace_back("left handle / remote hand (x)", color::kLeft);
  if (s.handle[kRight] || s.remote) legend.emplace_back("right handle / remote hand (x)", color::kRight);
  return legend;
}

}  // namespace

cv::Rect LegendBox(const RoomView& v, const SceneState& s, cv::Size size) {
  const cv::Point tl = v.ToPixel({-0.5 * v.size_x_m, 0.5 * v.size_y_m}) + cv::Point(6, 6);
  const cv::Point br = v.ToPixel({0.5 * v.size_x_m, -0.5 * v.size_y_m}) - cv::Point(6, 6);
  const cv::Rect corners[] = {cv::Rect(tl, size), cv::Rect(cv::Point(br.x - size.width, tl.y), size),
                              cv::Rect(cv::Point(tl.x, br.y - size.height), size), cv::Rect(br - cv::Point(size), size)};
  size_t best = 0, fewest = SIZE_MAX;
  for (size_t i = 0; i < 4; ++i) {
    const cv::Rect near(corners[i].tl() - cv::Point(12, 12), corners[i].size() + cv::Size(24, 24));
    size_t covered = 0;  // points under the legend or within 12 px of it
    for (const auto* line : {&s.path, &s.operator_trail, &s.platform_trail, &s.remote_trail})
      for (const auto& p : *line) covered += near.contains(v.ToPixel(p));
    if (covered < fewest) best = i, fewest = covered;
  }
  return corners[best];
}

void DrawScene(cv::Mat& img, const RoomView& v, const SceneState& s, const SceneStyle& style) {
  DrawPoses(img, v, s, style);
  DrawPathAndTrails(img, v, s);
  const LegendItems legend = SceneLegend(s, style);
  Legend(img, LegendBox(v, s, LegendSize(legend)).tl(), legend);
  if (!style.footer.empty()) Draw(img, FooterLabel(v, style.footer));
}

cv::Mat RenderTrajectory(const std::vector<TrajectoryPanel>& panels, const RoomView& v, const SceneStyle& style) {
  std::vector<cv::Mat> images;
  for (const auto& p : panels) {
    cv::Mat img = NewRoomImage(v, p.title);
    DrawScene(img, v, p.scene, style);
    images.push_back(img);
  }
  if (images.empty()) images.push_back(NewRoomImage(v, "no runs"));
  cv::Mat out;
  cv::hconcat(images, out);
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  std::vector<double> ticks;
  if (!(hi > lo) || max_ticks < 1 || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / max_ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::fabs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

cv::Mat RenderPlot(const PlotSpec& spec) {
  cv::Mat img(spec.size, CV_8UC3, kWhite);
  const int left = 80, right = 20, top = 40, bottom = 55;
  const cv::Rect area(left, top, spec.size.width - left - right, spec.size.height - top - bottom);
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0, y1 = -INFINITY;
  for (const auto& s : spec.series) {
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!(x1 > x0)) x0 = 0, x1 = 1;
  if (!(y1 > y0)) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  if (spec.y_range) std::tie(y0, y1) = *spec.y_range;
  auto X = [&](double x) { return area.x + (x - x0) / (x1 - x0) * area.width; };
  auto Y = [&](double y) { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; };

  const auto xt = NiceTicks(x0, x1, 10), yt = NiceTicks(y0, y1, 6);
  const int xd = TickDecimals(xt), yd = TickDecimals(yt);
  for (double t : xt) {
    const int px = cvRound(X(t));
    cv::line(img, {px, area.y}, {px, area.y + area.height}, color::kGrid, 1);
    cv::line(img, {px, area.y + area.height}, {px, area.y + area.height + 5}, kBlack, 1);
    Text(img, Format(t, xd), {px, area.y + area.height + 20}, 0.45, color::kText, Align::kCentre);
  }
  for (double t : yt) {
    const int py = cvRound(Y(t));
    cv::line(img, {area.x, py}, {area.x + area.width, py}, color::kGrid, 1);
    cv::line(img, {area.x - 5, py}, {area.x, py}, kBlack, 1);
    Text(img, Format(t, yd), {area.x - 8, py + 5}, 0.45, color::kText, Align::kRight);
  }
  cv::rectangle(img, area, kBlack, 1);
  Text(img, spec.x_label, {area.x + area.width / 2, spec.size.height - 10}, 0.5, color::kText, Align::kCentre);
  Text(img, spec.y_label, {8, top - 12}, 0.5);
  Text(img, spec.title, {spec.size.width / 2, 22}, 0.6, color::kText, Align::kCentre);

  cv::Mat roi = img(area);  // drawing into the ROI clips at the axes
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const auto& s : spec.series) {
    std::vector<cv::Point2d> pts;
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      pts.emplace_back(X(s.x[i]) - area.x, Y(s.y[i]) - area.y);
    }
    Polyline(roi, pts, s.colour, 2, s.dashed);
    if (pts.size() == 1) cv::circle(roi, pts[0], 3, s.colour, cv::FILLED);
    if (!s.label.empty()) legend.emplace_back(s.label, s.colour);
  }
  int base = 0, w = 0;
  for (const auto& l : legend) w = std::max(w, cv::getTextSize(l.first, kFont, 0.45, 1, &base).width);
  Legend(img, {area.x + area.width - w - 52, area.y + 8}, legend);
  return img;
}

namespace {

// The manipulability map's square: n x n pixels at (left, top) showing [-e, e]^2 of the arm's
// plane N.
struct MapSquare {
  int left, top, n;
  double e;
  cv::Point2d P(double x, double y) const {
    return cv::Point2d(left + (x + e) / (2 * e) * n, top + (e - y) / (2 * e) * n);
  }
  // An arc of radius r about the origin from -half_angle to half_angle.
  std::vector<cv::Point2d> Arc(double r, double half_angle) const {
    std::vector<cv::Point2d> pts;
    for (int k = 0; k <= 180; ++k) {
      const double a = -half_angle + 2 * half_angle * k / 180;
      pts.push_back(P(r * std::cos(a), r * std::sin(a)));
    }
    return pts;
  }
};

// The measure at each pixel of the square over its maximum (viridis), grey where the q3 limits
// do not reach.
cv::Mat ManipulabilityRaster(const Vishard7Model& model, const ManipulabilityOptimum& best,
                             const MapSquare& sq) {
  const int n = sq.n;
  const double e = sq.e;
  // Radii the q3 limits allow (q3 < 0: q_min is the most folded elbow).
  const double r_lo = RadiusFromQ3(model, model.q_min[2]), r_hi = RadiusFromQ3(model, model.q_max[2]);
  cv::Mat value(n, n, CV_8UC1), reach(n, n, CV_8UC1);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const double x = -e + (c + 0.5) * 2 * e / n, y = e - (r + 0.5) * 2 * e / n;
      const double rad = std::hypot(x, y);
      const bool ok = rad >= r_lo && rad <= r_hi;
      reach.at<uint8_t>(r, c) = ok ? 255 : 0;
      if (!ok) {
        value.at<uint8_t>(r, c) = 0;
        continue;
      }
      // Elbow angle of eq. (6) on the working branch q3 < 0; the measure depends on q3 only.
      const double c3 = (rad * rad - model.l2 * model.l2 - model.l3 * model.l3) / (2 * model.l2 * model.l3);
      const double q3 = -std::acos(std::clamp(c3, -1.0, 1.0));
      value.at<uint8_t>(r, c) = cv::saturate_cast<uint8_t>(255.0 * Manipulability(model, q3) / best.sigma);
    }
  }
  cv::Mat coloured;
  cv::applyColorMap(value, coloured, cv::COLORMAP_VIRIDIS);
  coloured.setTo(cv::Scalar(235, 235, 235), reach == 0);
  return coloured;
}

// The optimal radius (dashed), the workspace of the workspace-limit metric (r_min..r_max on the
// half plane x >= x_min, dotted) and the shoulder (cross).
void DrawWorkspace(cv::Mat& img, const MapSquare& sq, double r_opt, const ArmWorkspace& ws) {
  DashedPolyline(img, sq.Arc(r_opt, M_PI), kWhite, 2, 12, 8);
  const double a_out = std::acos(std::clamp(ws.x_min_m / ws.r_max_m, -1.0, 1.0));
  const double a_in = ws.r_min_m > 0 ? std::acos(std::clamp(ws.x_min_m / ws.r_min_m, -1.0, 1.0)) : M_PI;
  std::vector<cv::Point2d> outline = sq.Arc(ws.r_max_m, a_out), inner = sq.Arc(ws.r_min_m, a_in);
  outline.insert(outline.end(), inner.rbegin(), inner.rend());
  outline.push_back(outline.front());
  DashedPolyline(img, outline, kBlack, 1, 3, 3);
  cv::drawMarker(img, sq.P(0, 0), kWhite, cv::MARKER_CROSS, 12, 2);
}

// Ticks and labels of both axes, the frame around the square.
void DrawMapAxes(cv::Mat& img, const MapSquare& sq) {
  const int left = sq.left, top = sq.top, n = sq.n;
  const auto ticks = NiceTicks(-sq.e, sq.e, 8);
  const int d = TickDecimals(ticks);
  for (double t : ticks) {
    const cv::Point2d px = sq.P(t, -sq.e), py = sq.P(-sq.e, t);
    cv::line(img, px, px + cv::Point2d(0, 5), kBlack, 1);
    Text(img, Format(t, d), cv::Point(cvRound(px.x), top + n + 20), 0.42, color::kText, Align::kCentre);
    cv::line(img, py, py - cv::Point2d(5, 0), kBlack, 1);
    Text(img, Format(t, d), cv::Point(left - 8, cvRound(py.y) + 5), 0.42, color::kText, Align::kRight);
  }
  cv::rectangle(img, cv::Rect(left, top, n, n), kBlack, 1);
  Text(img, "x_N [m]", {left + n / 2, top + n + 44}, 0.5, color::kText, Align::kCentre);
  Text(img, "y_N [m]", {8, top - 10}, 0.5);
}

// The colour bar right of the square, 0..sigma_max.
void DrawColourBar(cv::Mat& img, const MapSquare& sq, double sigma_max) {
  const int top = sq.top, n = sq.n;
  const cv::Rect bar(sq.left + n + 30, top, 22, n);
  cv::Mat ramp(n, 1, CV_8UC1);
  for (int r = 0; r < n; ++r) ramp.at<uint8_t>(r, 0) = cv::saturate_cast<uint8_t>(255.0 * (n - 1 - r) / (n - 1));
  cv::Mat ramp_c;
  cv::applyColorMap(ramp, ramp_c, cv::COLORMAP_VIRIDIS);
  cv::resize(ramp_c, ramp_c, bar.size(), 0, 0, cv::INTER_NEAREST);
  ramp_c.copyTo(img(bar));
  cv::rectangle(img, bar, kBlack, 1);
  const auto bt = NiceTicks(0, sigma_max, 6);
  const int bd = TickDecimals(bt);
  for (double t : bt) {
    const int y = top + cvRound((1.0 - t / sigma_max) * (n - 1));
    cv::line(img, {bar.x + bar.width, y}, {bar.x + bar.width + 5, y}, kBlack, 1);
    Text(img, Format(t, bd), {bar.x + bar.width + 9, y + 5}, 0.42);
  }
  Text(img, "sigma_m [m/s]", {bar.x - 10, top - 10}, 0.45);
}

}  // namespace

cv::Mat RenderManipulabilityMap(const Vishard7Model& model, const ArmWorkspace& ws, int n) {
  const ManipulabilityOptimum best = ComputeManipulabilityOptimum(model);
  const int left = 70, top = 50, bottom = 75, right = 150;
  const MapSquare sq{left, top, n, 1.1 * (model.l2 + model.l3)};
  cv::Mat img(top + n + bottom, left + n + right, CV_8UC3, kWhite);
  ManipulabilityRaster(model, best, sq).copyTo(img(cv::Rect(left, top, n, n)));
  DrawWorkspace(img, sq, best.r_opt, ws);
  DrawMapAxes(img, sq);
  char title[160];
  std::snprintf(title, sizeof title, "Manipulability of one arm (eq. 12-16), r_opt = %.3f m (dashed)",
                best.r_opt);
  Text(img, title, {img.cols / 2, 26}, 0.55, color::kText, Align::kCentre);
  DrawColourBar(img, sq, best.sigma);
  char note[128];
  std::snprintf(note, sizeof note, "dotted: workspace r %.2f..%.2f m, x_N >= %.2f m (workspace limit)",
                ws.r_min_m, ws.r_max_m, ws.x_min_m);
  Text(img, note, {left, top + n + 68}, 0.4, color::kText);
  return img;
}

cv::Mat StackVertically(const std::vector<cv::Mat>& images) {
  int w = 0;
  for (const auto& m : images) w = std::max(w, m.cols);
  std::vector<cv::Mat> padded;
  for (const auto& m : images) {
    cv::Mat p;
    cv::copyMakeBorder(m, p, 0, 0, 0, w - m.cols, cv::BORDER_CONSTANT, kWhite);
    padded.push_back(p);
  }
  cv::Mat out;
  if (!padded.empty()) cv::vconcat(padded, out);
  return out;
}

}  // namespace tp::report
