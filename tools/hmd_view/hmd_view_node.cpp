#include "tools/hmd_view/hmd_view_node.hpp"

namespace tp::hmd {

HmdViewNode::HmdViewNode(Bus& bus, HeadView& view)
    : view_(&view),
      bodies_(bus, channels::kTrackingBodies),
      remote_(bus, channels::kRemoteState, ValidateRemoteStateForView),
      heartbeat_(bus, "tp-hmd-view"),
      head_watch_(view.config().head_stale_s, "TRACKING_BODIES"),
      remote_watch_(view.config().remote_stale_s, "REMOTE_STATE") {
  static const std::string kViewing;
  heartbeat_.Report({&head_watch_, &remote_watch_});
  life_.Configure(kViewing);
  life_.Activate(kViewing);
}

const cv::Mat& HmdViewNode::Step(double now_s, const LoopStats& stats) {
  if (bodies_.Get(&bodies_sample_)) {
    if (auto X = HeadPose(bodies_sample_.msg)) {
      X_WHd_ = *X;
      have_head_ = true;
    }
  }
  const bool head_fresh = head_watch_.Update(now_s, bodies_.Age(now_s)) && have_head_;
  const bool have_remote = remote_.Get(&remote_sample_);
  const bool remote_fresh = remote_watch_.Update(now_s, remote_.Age(now_s));
  const cv::Mat& frame = view_->Render(CameraPose(view_->config(), X_WHd_), have_remote ? &remote_sample_.msg : nullptr);
  std::string note;
  if (!have_head_) note = "no operator_head in TRACKING_BODIES";
  else if (!head_fresh) note = "head pose stale";
  if (!remote_fresh) note += std::string(note.empty() ? "" : ", ") + (have_remote ? "REMOTE_STATE stale" : "no REMOTE_STATE");
  if (note.empty()) {
    image_ = frame;
  } else {
    frame.copyTo(image_);
    DrawNote(&image_, note);
  }
  ++frames_;
  heartbeat_.Update(now_s, life_.heartbeat_state(), note, stats, bodies_.counters() + remote_.counters(),
                    head_watch_.stale_events() + remote_watch_.stale_events(), 0);
  return image_;
}

void HmdViewNode::Shutdown(double now_s, const LoopStats& stats) {
  static const std::string kShutdown = "shut down";
  life_.Deactivate(kShutdown);
  heartbeat_.PublishOnNextUpdate();
  heartbeat_.Update(now_s, life_.heartbeat_state(), life_.reason(), stats, bodies_.counters() + remote_.counters(),
                    head_watch_.stale_events() + remote_watch_.stale_events(), 0);
}

}  // namespace tp::hmd
