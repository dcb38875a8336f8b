#include "common/scenario/scenario.hpp"

#include <cmath>
#include <sstream>

#include "common/geometry/geometry.hpp"

namespace tp {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector2d Dir(double heading) { return Eigen::Vector2d(std::cos(heading), std::sin(heading)); }
Eigen::Vector2d Left(double heading) { return Eigen::Vector2d(-std::sin(heading), std::cos(heading)); }

// A point given as a name from `points` or as [x, y].
Eigen::Vector2d ReadPoint(const ConfigNode& node, const std::string& key,
                          const std::map<std::string, Eigen::Vector2d>& points) {
  const YAML::Node& n = node.yaml()[key];
  if (n.IsScalar()) {
    const std::string name = node.Require<std::string>(key);
    const auto it = points.find(name);
    if (it == points.end()) node.Fail(key, "unknown point '" + name + "'; define it under `points:`");
    return it->second;
  }
  const auto xy = node.GetList(key, {}, 2, Range{-100, 100});
  return Eigen::Vector2d(xy[0], xy[1]);
}

// The named points of the scenario (`points: {NAME: [x, y]}`).
std::map<std::string, Eigen::Vector2d> ReadPoints(const ConfigNode& root) {
  std::map<std::string, Eigen::Vector2d> out;
  const ConfigNode points = root.Child("points");
  if (points.yaml().IsDefined() && !points.yaml().IsNull()) {
    if (!points.yaml().IsMap()) root.Fail("points", "expected a map of names to [x, y]");
    for (const auto& kv : points.yaml()) {
      const std::string name = kv.first.as<std::string>();
      const auto p = points.GetList(name, {}, 2, Range{-100, 100});
      out[name] = Eigen::Vector2d(p[0], p[1]);
    }
  }
  return out;
}

// One entry of `segments:`; points named in it are looked up in `points`.
ScenarioSegment ReadSegment(const ConfigNode& s, const std::map<std::string, Eigen::Vector2d>& points) {
  ScenarioSegment seg;
  const std::string type =
      s.GetChoice("type", "", {"line", "arc", "zigzag", "circle", "line_to", "stand"});
  if (type == "line") {
    seg.type = ScenarioSegment::Type::kLine;
    seg.length_m = s.Require<double>("length_m", Range{0.01, 100});
  } else if (type == "arc") {
    seg.type = ScenarioSegment::Type::kArc;
    seg.radius_m = s.Require<double>("radius_m", Range{0.1, 100});
    seg.angle_rad = s.Require<double>("angle_deg", Range{-720, 720}) * kDeg;
    if (seg.angle_rad == 0) s.Fail("angle_deg", "an arc needs a non-zero angle");
  } else if (type == "circle") {
    seg.type = ScenarioSegment::Type::kCircle;
    seg.radius_m = s.Require<double>("radius_m", Range{0.1, 100});
    seg.angle_rad = s.Get("angle_deg", 360.0, Range{-720, 720}) * kDeg;
    if (seg.angle_rad == 0) s.Fail("angle_deg", "a circle needs a non-zero angle");
    seg.face = true;
    seg.face_centre = true;
  } else if (type == "zigzag") {
    seg.type = ScenarioSegment::Type::kZigzag;
    seg.legs = s.Require<int>("legs", Range{1, 100});
    seg.leg_length_m = s.Require<double>("leg_length_m", Range{0.05, 100});
    seg.angle_rad = s.Require<double>("angle_deg", Range{1, 89}) * kDeg;
    seg.zigzag_left_first = s.GetChoice("first", "left", {"left", "right"}) == "left";
  } else if (type == "line_to") {
    seg.type = ScenarioSegment::Type::kLineTo;
    seg.point = ReadPoint(s, "point", points);
  } else {
    seg.type = ScenarioSegment::Type::kStand;
    seg.duration_s = s.Require<double>("duration_s", Range{0, 3600});
  }
  if (s.Has("face")) {
    seg.face = true;
    seg.face_centre = false;
    seg.face_point = ReadPoint(s, "face", points);
  }
  return seg;
}

// `timing:`, the defaults from `tm`.
void ReadTiming(const ConfigNode& t, ScenarioTiming* tm) {
  tm->settle_s = t.Get("settle_s", tm->settle_s, Range{0, 600});
  tm->grip_at_s = t.Get("grip_at_s", tm->grip_at_s, Range{0, 600});
  tm->grip_ramp_s = t.Get("grip_ramp_s", tm->grip_ramp_s, Range{0, 10});
  tm->lift_m = t.Get("lift_m", tm->lift_m, Range{-0.3, 0.3});
  tm->lift_s = t.Get("lift_s", tm->lift_s, Range{0.01, 10});
  tm->end_hold_s = t.Get("end_hold_s", tm->end_hold_s, Range{0, 600});
  tm->release_at_end = t.Get("release_at_end", tm->release_at_end);
}

// Throws unless the path stays inside the room minus its margin.
void CheckPathInsideRoom(const Scenario& sc) {
  const double lim = sc.room_half_size_m - sc.room_margin_m;
  for (const PathSample& p : SamplePath(sc, 0.05)) {
    if (std::abs(p.p.x()) > lim || std::abs(p.p.y()) > lim) {
      std::ostringstream os;
      os << sc.file << ": the path leaves the room: segment " << p.segment << " reaches ("
         << p.p.x() << ", " << p.p.y() << "), the room allows |x|, |y| <= " << lim
         << " m (half size " << sc.room_half_size_m << " m minus margin " << sc.room_margin_m
         << " m); shorten the segment or move `start`";
      throw ConfigError(os.str());
    }
  }
}

// Appends the samples of the segments, one after the other, to the start point (SamplePath).
class PathSampler {
 public:
  PathSampler(const Scenario& sc, double spacing_m) : ds_(spacing_m > 1e-4 ? spacing_m : 1e-4) {
    PathSample start;
    start.p = sc.start;
    start.heading = sc.start_heading;
    start.s = 0;
    out_.push_back(start);
  }

  // Segment k, from where the path is now.
  void Add(int k, const ScenarioSegment& g) {
    const Eigen::Vector2d p0 = out_.back().p;
    const double h0 = out_.back().heading;
    switch (g.type) {
      case ScenarioSegment::Type::kLine: Line(h0, g.length_m, k, g); break;
      case ScenarioSegment::Type::kArc:
      case ScenarioSegment::Type::kCircle: Arc(k, g); break;
      case ScenarioSegment::Type::kZigzag: Zigzag(k, g); break;
      case ScenarioSegment::Type::kLineTo: {
        const Eigen::Vector2d d = g.point - p0;
        if (d.norm() < 1e-6) break;
        Line(std::atan2(d.y(), d.x()), d.norm(), k, g);
        break;
      }
      case ScenarioSegment::Type::kStand: {
        Emit(p0, h0, k, g, false, Eigen::Vector2d::Zero());
        out_.back().pause_s = g.duration_s;
        break;
      }
    }
  }

  std::vector<PathSample> Take() { return std::move(out_); }

 private:
  void Emit(const Eigen::Vector2d& p, double heading, int seg, const ScenarioSegment& g,
            bool on_circle, const Eigen::Vector2d& centre) {
    PathSample x;
    x.s = out_.back().s + (p - out_.back().p).norm();
    x.p = p;
    x.heading = heading;
    x.segment = seg;
    x.face = g.face;
    x.face_point = g.face_centre ? centre : g.face_point;
    x.on_circle = on_circle;
    x.circle_centre = centre;
    out_.push_back(x);
  }

  void Line(double heading, double length, int seg, const ScenarioSegment& g) {
    const Eigen::Vector2d p0 = out_.back().p;
    // The turn onto the new direction happens on the spot: a sample at the same place.
    if (std::abs(WrapAngle(heading - out_.back().heading)) > 1e-9) Emit(p0, heading, seg, g, false, Eigen::Vector2d::Zero());
    const int n = std::max(1, static_cast<int>(std::ceil(length / ds_)));
    for (int i = 1; i <= n; ++i) Emit(p0 + Dir(heading) * (length * i / n), heading, seg, g, false, Eigen::Vector2d::Zero());
  }

  void Arc(int k, const ScenarioSegment& g) {
    const Eigen::Vector2d p0 = out_.back().p;
    const double h0 = out_.back().heading;
    const bool circle = g.type == ScenarioSegment::Type::kCircle;
    const double sign = g.angle_rad > 0 ? 1.0 : -1.0;
    const Eigen::Vector2d c = p0 + sign * g.radius_m * Left(h0);
    const Eigen::Vector2d r0 = p0 - c;
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(g.angle_rad) * g.radius_m / ds_)));
    if (circle) out_.back().on_circle = false;  // the entry point belongs to the previous segment
    for (int i = 1; i <= n; ++i) {
      const double phi = g.angle_rad * i / n;
      const Eigen::Vector2d p = c + Eigen::Rotation2Dd(phi) * r0;
      Emit(p, WrapAngle(h0 + phi), k, g, circle, c);
    }
  }

  void Zigzag(int k, const ScenarioSegment& g) {
    const double h0 = out_.back().heading;
    double side = g.zigzag_left_first ? 1.0 : -1.0;
    for (int leg = 0; leg < g.legs; ++leg) {
      Line(WrapAngle(h0 + side * g.angle_rad), g.leg_length_m, k, g);
      side = -side;
    }
    Emit(out_.back().p, h0, k, g, false, Eigen::Vector2d::Zero());  // back to the mean direction: another abrupt turn
  }

  double ds_;
  std::vector<PathSample> out_;
};

}  // namespace

Scenario LoadScenario(const ConfigNode& root) {
  Scenario sc;
  sc.file = root.file();
  sc.name = root.Require<std::string>("name");
  sc.description = root.Get<std::string>("description", "");
  sc.room_half_size_m = root.Get("room.half_size_m", sc.room_half_size_m, Range{0.5, 50});
  sc.room_margin_m = root.Get("room.margin_m", sc.room_margin_m, Range{0, 5});
  const ConfigNode start = root.Child("start");
  const auto xy = start.GetList("xy", {0.0, 0.0}, 2, Range{-100, 100});
  sc.start = Eigen::Vector2d(xy[0], xy[1]);
  sc.start_heading = WrapAngle(start.Get("heading_deg", 0.0, Range{-360, 360}) * kDeg);
  sc.points = ReadPoints(root);
  for (const ConfigNode& s : root.Children("segments")) sc.segments.push_back(ReadSegment(s, sc.points));
  ReadTiming(root.Child("timing"), &sc.timing);
  sc.style = root.GetChoice("style", sc.style, {"unexperienced", "experienced", "nominal"});
  root.CheckAllKeysUsed();
  CheckPathInsideRoom(sc);
  return sc;
}

Scenario LoadScenarioFile(const std::string& path) { return LoadScenario(ConfigNode::LoadFile(path)); }

std::vector<PathSample> SamplePath(const Scenario& sc, double spacing_m) {
  PathSampler sampler(sc, spacing_m);
  for (int k = 0; k < static_cast<int>(sc.segments.size()); ++k) sampler.Add(k, sc.segments[k]);
  return sampler.Take();
}

std::vector<Eigen::Vector2d> ScenarioPolyline(const Scenario& scenario, double spacing_m) {
  std::vector<Eigen::Vector2d> pts;
  for (const PathSample& s : SamplePath(scenario, spacing_m)) {
    if (pts.empty() || (s.p - pts.back()).norm() > 1e-9) pts.push_back(s.p);
  }
  return pts;
}

double PathLength(const std::vector<PathSample>& samples) {
  return samples.empty() ? 0.0 : samples.back().s;
}

}  // namespace tp
