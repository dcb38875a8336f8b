#include "tools/report/live.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/node.hpp"
#include "tools/report/pictures.hpp"

namespace tp::report {

namespace {
constexpr size_t kMaxTrail = 20000;  // points per trail (1 cm steps: 200 m of walking)
constexpr int kStatusWidth = 300;    // status column right of the room [px]

std::string ValidateEstop(const estop_t&) { return ""; }
}  // namespace

LiveView::LiveView(Bus& bus, const ReportConfig& config, ScenarioPath scenario)
    : config_(config),
      scenario_(std::move(scenario)),
      view_(MakeRoomView(config)),
      style_(MakeSceneStyle(config, nullptr)),
      torso_(bus, channels::kTrackingOperator, ValidateTrackingOperator),
      platform_(bus, channels::kPlatformState, ValidatePlatformState),
      target_(bus, channels::kPlatformTarget, ValidatePlatformTarget),
      left_(bus, channels::HapticState("LEFT"),
            [](const haptic_state_t& m) {
              const std::string r = ValidateHapticState(m);
              return r.empty() && m.side != haptic_state_t::LEFT ? "side is not LEFT" : r;
            }),
      right_(bus, channels::HapticState("RIGHT"),
             [](const haptic_state_t& m) {
               const std::string r = ValidateHapticState(m);
               return r.empty() && m.side != haptic_state_t::RIGHT ? "side is not RIGHT" : r;
             }),
      remote_(bus, channels::kRemoteState, ValidateRemoteState),
      heartbeat_(bus, channels::kHeartbeat, ValidateHeartbeat, Publishers::kMany),
      estop_(bus, channels::kEstop, ValidateEstop, Publishers::kMany) {
  torso_.OnMessage([this](const Sample<tracking_operator_t>& s) {
    Extend(&operator_trail_, Eigen::Vector2d(s.msg.p_WT[0], s.msg.p_WT[1]));
  });
  platform_.OnMessage([this](const Sample<platform_state_t>& s) { ExtendPlatform(s.msg); });
  remote_.OnMessage([this](const Sample<remote_state_t>& s) {
    Extend(&remote_trail_, Eigen::Vector2d(s.msg.base_x, s.msg.base_y));
  });
  heartbeat_.OnMessage([this](const Sample<heartbeat_t>& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    processes_[s.msg.process] = ProcessSeen{s.msg.state, s.msg.status, s.receive_time_s};
  });
}

void LiveView::ExtendPlatform(const platform_state_t& m) {
  // As FromFirstFix: the estimate before its first tracked pose is W's origin, no pose.
  if (m.tracking_fused && !platform_fixed_) {
    std::lock_guard<std::mutex> lock(mutex_);
    platform_trail_.clear();
    platform_fixed_ = true;
  }
  Extend(&platform_trail_, Eigen::Vector2d(m.x, m.y));
}

void LiveView::Extend(std::vector<Eigen::Vector2d>* trail, const Eigen::Vector2d& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!trail->empty() && (p - trail->back()).norm() < 0.01) return;
  if (trail->size() >= kMaxTrail) trail->erase(trail->begin(), trail->begin() + kMaxTrail / 2);
  trail->push_back(p);
}

SceneState LiveView::Snapshot() const {
  SceneState s;
  s.path = scenario_.path;
  // Times in the snapshot are not used by the drawing; samples keep the publisher's utime in seconds.
  if (auto m = torso_.Latest()) s.torso = ToSample(m->msg, 0);
  if (auto m = platform_.Latest()) s.platform = ToSample(m->msg, 0);
  if (auto m = target_.Latest()) s.target = ToSample(m->msg, 0);
  if (auto m = left_.Latest()) s.handle[kLeft] = ToSample(m->msg, 0);
  if (auto m = right_.Latest()) s.handle[kRight] = ToSample(m->msg, 0);
  if (auto m = remote_.Latest()) s.remote = ToSample(m->msg, 0);
  std::lock_guard<std::mutex> lock(mutex_);
  s.operator_trail = operator_trail_;
  s.platform_trail = platform_trail_;
  s.remote_trail = remote_trail_;
  return s;
}

int64_t LiveView::rejected() const {
  int64_t n = 0;
  for (const RxCounters& c : {torso_.counters(), platform_.counters(), target_.counters(), left_.counters(),
                              right_.counters(), remote_.counters(), heartbeat_.counters()})
    n += c.rejected;
  return n;
}

cv::Mat LiveView::Render() const {
  const SceneState scene = Snapshot();
  SceneStyle style = style_;
  for (const auto& h : scene.handle)
    if (h && h->r_opt > 0) style.r_opt_m = h->r_opt;
  char footer[200];
  const double v_P = scene.platform ? std::hypot(scene.platform->vx, scene.platform->vy) : NAN;
  std::snprintf(footer, sizeof footer, "platform %.2f m/s   manipulability L %.3f  R %.3f m/s",
                v_P, scene.handle[kLeft] ? scene.handle[kLeft]->manipulability : NAN,
                scene.handle[kRight] ? scene.handle[kRight]->manipulability : NAN);
  style.footer = footer;
  cv::Mat room = NewRoomImage(view_, "tp live view (q or Esc to quit)");
  DrawScene(room, view_, scene, style);

  cv::Mat status(room.rows, kStatusWidth, CV_8UC3, cv::Scalar(250, 250, 250));
  int y = 30;
  auto line = [&](const std::string& text, const cv::Scalar& colour, double scale = 0.45) {
    cv::putText(status, text, {10, y}, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
    y += 20;
  };
  if (auto e = estop_.Latest(); e && e->msg.engaged) {
    cv::rectangle(status, cv::Rect(0, 8, kStatusWidth, 48), cv::Scalar(0, 0, 220), cv::FILLED);
    y = 28;
    line("E-STOP engaged", cv::Scalar(255, 255, 255), 0.6);
    line(e->msg.source + ": " + e->msg.reason, cv::Scalar(255, 255, 255), 0.4);
    y += 8;
  }
  line("processes (TP_HEARTBEAT)", color::kText, 0.5);
  static const char* kStates[] = {"STARTING", "RUNNING", "SAFE_STOP", "ESTOPPED", "FAULT", "HOLD"};
  const double now = MonotonicSeconds();
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [name, p] : processes_) {
    const double age = now - p.receive_time_s;
    const bool silent = age > 1.0;
    const char* state = p.state >= 0 && p.state <= 5 ? kStates[p.state] : "?";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s  %s%s", name.c_str(), silent ? "SILENT" : state,
                  p.status.empty() ? "" : (" (" + p.status + ")").c_str());
    const cv::Scalar colour = silent || p.state >= heartbeat_t::SAFE_STOP ? cv::Scalar(0, 0, 200)
                              : p.state == heartbeat_t::RUNNING       ? cv::Scalar(0, 140, 0)
                                                                       : color::kText;
    line(buf, colour, 0.4);
  }
  if (processes_.empty()) line("(none heard yet)", color::kText, 0.4);
  y += 10;
  char buf[64];
  std::snprintf(buf, sizeof buf, "rejected messages: %lld", static_cast<long long>(rejected()));
  line(buf, rejected() ? cv::Scalar(0, 0, 200) : color::kText, 0.4);
  cv::Mat out;
  cv::hconcat(room, status, out);
  return out;
}

bool DisplayAvailable(std::string* why) {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((x && *x) || (wayland && *wayland)) return true;
  if (why)
    *why = "the live view needs a display, but neither DISPLAY nor WAYLAND_DISPLAY is set "
           "(run it on a desktop or through ssh -X; without a display, record a session and run "
           "tp-report SESSION for the PNG pictures)";
  return false;
}

void RunLiveWindow(const LiveView& view, double rate_hz, double duration_s) {
  std::string why;
  if (!DisplayAvailable(&why)) throw std::runtime_error(why);
  const std::string window = "tp live view";
  try {
    cv::namedWindow(window, cv::WINDOW_AUTOSIZE);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot open an OpenCV window (" + std::string(e.what()) +
                             "); is OpenCV built with GUI support and the display reachable?");
  }
  const int wait_ms = std::max(1, static_cast<int>(1000.0 / rate_hz));
  const double start = MonotonicSeconds();
  while (!StopRequested()) {
    if (duration_s > 0 && MonotonicSeconds() - start > duration_s) break;
    cv::imshow(window, view.Render());
    const int key = cv::waitKey(wait_ms);
    if (key == 'q' || key == 27) break;
    if (cv::getWindowProperty(window, cv::WND_PROP_VISIBLE) < 1) break;
  }
  cv::destroyAllWindows();
}

}  // namespace tp::report
