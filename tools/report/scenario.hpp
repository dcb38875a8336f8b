#pragma once
// The parts of a scenario file (config/scenarios/*.yaml, owned by tp-master-sim) that the report draws:
// the path polyline in W and the goal of the carried object.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tp::report {

struct ScenarioPath {
  std::string name;                      // `name` key, else the file stem
  std::vector<Eigen::Vector2d> path;     // polyline in W [m]; empty when the file has none
  std::optional<Eigen::Vector2d> goal;   // where the box should end (the path's end point E)
  std::string note;                      // why no path could be read ("" when it could)
};

// A tp-master-sim scenario (with `segments`) gives its nominal path (tp::ScenarioPolyline) and its
// end as the goal. Otherwise reads `path` (or `waypoints`): a list of [x, y] pairs or {x, y} maps in W [m]; and `goal` (or
// `box_goal`, `end`) as [x, y]. Without a goal key, the last path point is the goal. Other keys are
// left to their owner. Throws std::runtime_error on unreadable YAML or malformed points.
ScenarioPath LoadScenarioPath(const std::string& file);

}  // namespace tp::report
