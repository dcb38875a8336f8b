#include "tools/hmd_view/session_video.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "tools/log/log_io.hpp"

namespace tp::hmd {

namespace {

// The receive times of the log's first and last event [us]; throws when it has none.
std::pair<int64_t, int64_t> LogSpan(const log::SessionPaths& paths) {
  int64_t first_us = -1, last_us = -1;
  log::ForEachEvent(paths.logs, [&](const log::EventView& e) {
    if (first_us < 0) first_us = e.timestamp;
    last_us = std::max(last_us, e.timestamp);
    return true;
  });
  if (first_us < 0) throw std::runtime_error(paths.log + ": the log has no events, so no head view");
  return {first_us, last_us};
}

// Opens `writer` on out_mp4 (its folder created) with the configured codec, rate and size.
void OpenVideo(const HeadViewConfig& config, const std::string& out_mp4, cv::VideoWriter* writer) {
  const CameraModel& cam = config.camera;
  const std::string& cc = config.codec;
  std::filesystem::create_directories(std::filesystem::absolute(out_mp4).parent_path());
  writer->open(out_mp4, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]),
               config.rate_hz, cv::Size(cam.width, cam.height));
  if (!writer->isOpened())
    throw std::runtime_error("cannot write " + out_mp4 + " with codec " + cc +
                             " (OpenCV's FFmpeg backend; try video.codec: mp4v in config/hmd_view.yaml)");
}

// The frames of the video, written in order as the log's time passes them, each from the latest
// valid head pose and REMOTE_STATE before it.
class FrameWriter {
 public:
  FrameWriter(HeadView& view, cv::VideoWriter& writer, int64_t first_us, int64_t total,
              const std::string& frame_png, const std::function<void(int64_t, int64_t)>& progress,
              SessionVideo* out)
      : view_(view), writer_(writer), first_us_(first_us), total_(total), still_(total / 2),
        frame_png_(frame_png), progress_(progress), out_(*out) {}

  // Writes every frame due before t_us (at or before it when inclusive).
  void EmitUntil(int64_t t_us, bool inclusive) {
    const double rate = view_.config().rate_hz;
    const CameraModel& cam = view_.config().camera;
    while (next_ < total_) {
      const int64_t frame_us = first_us_ + static_cast<int64_t>(std::llround(1e6 * next_ / rate));
      if (inclusive ? frame_us > t_us : frame_us >= t_us) break;
      const Eigen::Isometry3d X_RC =
          CameraPose(view_.config(), X_WHd_.value_or(Eigen::Isometry3d::Identity()));
      cv::Mat image;
      if (X_WHd_) {
        image = view_.Render(X_RC, have_state_ ? &state_ : nullptr);
      } else {
        image = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(60, 60, 60));
        DrawNote(&image, "no operator_head in TRACKING_BODIES yet");
        ++out_.frames_without_head;
      }
      writer_.write(image);
      if (next_ == still_ && !frame_png_.empty() && !cv::imwrite(frame_png_, image))
        throw std::runtime_error("cannot write " + frame_png_);
      ++next_;
      if (progress_ && (next_ % 300 == 0 || next_ == total_)) progress_(next_, total_);
    }
  }

  // Takes a logged event: a head pose or a remote state (validated; rejected ones counted).
  void Take(const log::EventView& e) {
    if (*e.channel == channels::kTrackingBodies) {
      if (!DecodeAndValidate<tracking_bodies_t>(e.data, e.size, {}, &bodies_).empty()) {
        ++out_.rejected;
      } else if (auto X = HeadPose(bodies_)) {
        X_WHd_ = X;
        ++out_.head_poses;
      }
    } else if (*e.channel == channels::kRemoteState) {
      if (!DecodeAndValidate(e.data, e.size, validate_state_, &candidate_).empty()) {
        ++out_.rejected;
      } else {
        std::swap(state_, candidate_);
        have_state_ = true;
        ++out_.remote_states;
      }
    }
  }

  int64_t written() const { return next_; }

 private:
  HeadView& view_;
  cv::VideoWriter& writer_;
  const int64_t first_us_, total_, still_;
  const std::string& frame_png_;
  const std::function<void(int64_t, int64_t)>& progress_;
  SessionVideo& out_;
  const Validator<remote_state_t> validate_state_ = ValidateRemoteStateForView;
  std::optional<Eigen::Isometry3d> X_WHd_;
  remote_state_t state_, candidate_;
  bool have_state_ = false;
  tracking_bodies_t bodies_;
  int64_t next_ = 0;
};

}  // namespace

SessionVideo RenderSessionVideo(HeadView& view, const std::string& session, const std::string& out_mp4,
                                const std::string& frame_png,
                                const std::function<void(int64_t, int64_t)>& progress) {
  const log::SessionPaths paths = log::ResolveSession(session);
  // First pass: the time span, hence the frame count.
  const auto [first_us, last_us] = LogSpan(paths);
  SessionVideo out;
  out.path = out_mp4;
  out.frame_png = frame_png;
  out.duration_s = 1e-6 * static_cast<double>(last_us - first_us);
  const int64_t total = static_cast<int64_t>(std::floor(out.duration_s * view.config().rate_hz + 1e-9)) + 1;
  cv::VideoWriter writer;
  OpenVideo(view.config(), out_mp4, &writer);
  FrameWriter frames(view, writer, first_us, total, frame_png, progress, &out);
  log::ForEachEvent(paths.logs, [&](const log::EventView& e) {
    frames.EmitUntil(e.timestamp, false);
    frames.Take(e);
    return true;
  });
  frames.EmitUntil(last_us, true);
  writer.release();
  out.frames = frames.written();
  if (out.head_poses == 0)
    throw std::runtime_error(paths.log + ": no TRACKING_BODIES message with an operator_head pose (was " +
                             "tp-tracking running and its body roles set, config/tracking.yaml?)");
  return out;
}

}  // namespace tp::hmd
