#pragma once
// The live top-down view: the latest messages of the running system drawn with the same code as
// trajectory.png.
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/runtime/messages.hpp"
#include "tools/report/draw.hpp"
#include "tools/report/report.hpp"
#include "tp/estop_t.hpp"

namespace tp::report {

class LiveView {
 public:
  // Subscribes on `bus`; draw with Render() from any thread while the bus is being handled.
  LiveView(Bus& bus, const ReportConfig& config, ScenarioPath scenario);
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  // The latest state of every stream with the trails so far.
  SceneState Snapshot() const;
  // Draws the room and a status column (processes from TP_HEARTBEAT, e-stop, rejected inputs).
  cv::Mat Render() const;
  // Messages rejected by the validators, summed over the inputs.
  int64_t rejected() const;

 private:
  struct ProcessSeen {
    int state = 0;
    std::string status;
    double receive_time_s = 0;
  };
  void Extend(std::vector<Eigen::Vector2d>* trail, const Eigen::Vector2d& p);
  void ExtendPlatform(const platform_state_t& m);

  ReportConfig config_;
  ScenarioPath scenario_;
  RoomView view_;
  SceneStyle style_;
  Subscriber<tracking_operator_t> torso_;
  Subscriber<platform_state_t> platform_;
  Subscriber<platform_target_t> target_;
  Subscriber<haptic_state_t> left_, right_;
  Subscriber<remote_state_t> remote_;
  Subscriber<heartbeat_t> heartbeat_;
  Subscriber<estop_t> estop_;
  mutable std::mutex mutex_;
  std::vector<Eigen::Vector2d> operator_trail_, platform_trail_, remote_trail_;
  std::map<std::string, ProcessSeen> processes_;
  bool platform_fixed_ = false;  // a PLATFORM_STATE with tracking_fused arrived (bus thread only)
};

// True when a window can be opened; otherwise false and *why says what is missing.
bool DisplayAvailable(std::string* why);

// Opens an OpenCV window and redraws `view` at rate_hz until 'q' or Esc, the window is closed,
// SIGINT/SIGTERM, or duration_s (> 0) has passed. Throws std::runtime_error with a clear message when
// there is no display or the window cannot be opened.
void RunLiveWindow(const LiveView& view, double rate_hz, double duration_s);

}  // namespace tp::report
