#pragma once
// tp-hmd-view: the head-mounted view live. A 30 Hz timer loop at normal priority renders the
// latest operator_head pose (TRACKING_BODIES) and REMOTE_STATE; it only listens (its one output is
// TP_HEARTBEAT), so no other process ever waits for it, and a frame that takes longer than a
// period makes the loop skip the slots it missed: frames are dropped, nothing else is delayed.
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "common/runtime/lifecycle.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "tools/hmd_view/head_view.hpp"

namespace tp::hmd {

class HmdViewNode {
 public:
  // Subscribes on `bus`; `view` must outlive the node.
  HmdViewNode(Bus& bus, HeadView& view);
  // One frame at monotonic time now_s from the latest inputs; publishes the heartbeat when due.
  // Stale or missing inputs are drawn from the last valid ones with a note in the image.
  const cv::Mat& Step(double now_s, const LoopStats& stats);
  // A clean shutdown: Deactivate and the last heartbeat published at once.
  void Shutdown(double now_s, const LoopStats& stats);
  int64_t frames() const { return frames_; }

 private:
  HeadView* view_;
  Subscriber<tracking_bodies_t> bodies_;
  Subscriber<remote_state_t> remote_;
  HeartbeatPublisher heartbeat_;
  Lifecycle life_;  // the heartbeat state (the view is stopped by nothing; its note is the status)
  StaleWatch head_watch_, remote_watch_;
  Sample<tracking_bodies_t> bodies_sample_;
  Sample<remote_state_t> remote_sample_;
  Eigen::Isometry3d X_WHd_ = Eigen::Isometry3d::Identity();
  bool have_head_ = false;
  cv::Mat image_;
  int64_t frames_ = 0;
};

}  // namespace tp::hmd
