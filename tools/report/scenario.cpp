#include "tools/report/scenario.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "common/scenario/scenario.hpp"

namespace tp::report {

namespace {

Eigen::Vector2d ReadPoint(const YAML::Node& n, const std::string& where) {
  try {
    Eigen::Vector2d p;
    if (n.IsSequence() && n.size() >= 2) {
      p = Eigen::Vector2d(n[0].as<double>(), n[1].as<double>());
    } else if (n.IsMap() && n["x"] && n["y"]) {
      p = Eigen::Vector2d(n["x"].as<double>(), n["y"].as<double>());
    } else {
      throw std::runtime_error("expected [x, y] or {x: .., y: ..}");
    }
    if (!p.allFinite()) throw std::runtime_error("not finite");
    return p;
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": bad point (" + e.what() + ")");
  }
}

}  // namespace

ScenarioPath LoadScenarioPath(const std::string& file) {
  ScenarioPath s;
  s.name = std::filesystem::path(file).stem().string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("scenario '" + file + "': " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("scenario '" + file + "': expected a YAML map");
  if (root["name"] && root["name"].IsScalar()) s.name = root["name"].Scalar();
  if (root["segments"]) {  // a tp-master-sim scenario: the nominal path it walks
    const Scenario sc = LoadScenarioFile(file);  // throws ConfigError naming file and key
    s.path = ScenarioPolyline(sc, 0.02);
    if (!s.path.empty()) s.goal = s.path.back();
    return s;
  }
  for (const char* key : {"path", "waypoints"}) {
    const YAML::Node list = root[key];
    if (!list) continue;
    if (!list.IsSequence())
      throw std::runtime_error("scenario '" + file + "': '" + key + "' must be a list of points");
    for (size_t i = 0; i < list.size(); ++i)
      s.path.push_back(ReadPoint(list[i], file + ": " + key + "[" + std::to_string(i) + "]"));
    break;
  }
  for (const char* key : {"goal", "box_goal", "end"}) {
    if (root[key]) {
      s.goal = ReadPoint(root[key], file + ": " + key);
      break;
    }
  }
  if (!s.goal && !s.path.empty()) s.goal = s.path.back();
  if (s.path.empty()) s.note = "scenario '" + file + "' has no 'path' or 'waypoints' list; no path drawn";
  return s;
}

}  // namespace tp::report
