#pragma once
// The report's pictures: trajectory.png (Fig. 14 style), manipulability.png, manipulability_map.png
// (Fig. 8 style), passivity.png (each arm's channel energy and what its passivity controllers
// dissipated, tools/report/passivity.hpp).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tools/report/draw.hpp"
#include "tools/report/report.hpp"

namespace tp::report {

// One evaluated run with what it was computed from.
struct RunInput {
  const Session* session = nullptr;
  const RunMetrics* metrics = nullptr;
  const ScenarioPath* scenario = nullptr;  // may be null
};

RoomView MakeRoomView(const ReportConfig& config);
SceneStyle MakeSceneStyle(const ReportConfig& config, const Session* session);
// The room at the end of a run with the trails of the whole run.
SceneState FinalScene(const RunInput& run);

cv::Mat TrajectoryPicture(const std::vector<RunInput>& runs, const ReportConfig& config);
cv::Mat ManipulabilityPicture(const std::vector<RunInput>& runs);
cv::Mat ManipulabilityMapPicture(const ReportConfig& config);
// Per run and arm: the observed channel energy of each side and the channel's total over time
// (left), and the cumulative energy each side's controller dissipated (right).
cv::Mat PassivityPicture(const std::vector<RunInput>& runs);

// Writes the four PNGs into out_dir (created if needed). Returns the files written; throws
// std::runtime_error when a file cannot be written.
std::vector<std::string> WritePictures(const std::vector<RunInput>& runs, const ReportConfig& config,
                                       const std::string& out_dir);

}  // namespace tp::report
