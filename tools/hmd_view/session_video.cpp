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

SessionVideo RenderSessionVideo(HeadView& view, const std::string& session, const std::string& out_mp4,
                                const std::string& frame_png,
                                const std::function<void(int64_t, int64_t)>& progress) {
  const log::SessionPaths paths = log::ResolveSession(session);
  // First pass: the time span, hence the frame count.
  int64_t first_us = -1, last_us = -1;
  log::ForEachEvent(paths.logs, [&](const log::EventView& e) {
    if (first_us < 0) first_us = e.timestamp;
    last_us = std::max(last_us, e.timestamp);
    return true;
  });
  if (first_us < 0) throw std::runtime_error(paths.log + ": the log has no events, so no head view");

  SessionVideo out;
  out.path = out_mp4;
  out.frame_png = frame_png;
  out.duration_s = 1e-6 * static_cast<double>(last_us - first_us);
  const double rate = view.config().rate_hz;
  const int64_t total = static_cast<int64_t>(std::floor(out.duration_s * rate + 1e-9)) + 1;
  const int64_t still = total / 2;

  const CameraModel& cam = view.config().camera;
  const std::string& cc = view.config().codec;
  std::filesystem::create_directories(std::filesystem::absolute(out_mp4).parent_path());
  cv::VideoWriter writer(out_mp4, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]), rate,
                         cv::Size(cam.width, cam.height));
  if (!writer.isOpened())
    throw std::runtime_error("cannot write " + out_mp4 + " with codec " + cc +
                             " (OpenCV's FFmpeg backend; try video.codec: mp4v in config/hmd_view.yaml)");

  std::optional<Eigen::Isometry3d> X_WHd;
  remote_state_t state;
  bool have_state = false;
  tracking_bodies_t bodies;
  remote_state_t candidate;
  const Validator<remote_state_t> validate_state = ValidateRemoteStateForView;
  int64_t next = 0;
  auto emit_until = [&](int64_t t_us, bool inclusive) {
    while (next < total) {
      const int64_t frame_us = first_us + static_cast<int64_t>(std::llround(1e6 * next / rate));
      if (inclusive ? frame_us > t_us : frame_us >= t_us) break;
      const Eigen::Isometry3d X_RC =
          CameraPose(view.config(), X_WHd.value_or(Eigen::Isometry3d::Identity()));
      cv::Mat image;
      if (X_WHd) {
        image = view.Render(X_RC, have_state ? &state : nullptr);
      } else {
        image = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(60, 60, 60));
        DrawNote(&image, "no operator_head in TRACKING_BODIES yet");
        ++out.frames_without_head;
      }
      writer.write(image);
      if (next == still && !frame_png.empty() && !cv::imwrite(frame_png, image))
        throw std::runtime_error("cannot write " + frame_png);
      ++next;
      if (progress && (next % 300 == 0 || next == total)) progress(next, total);
    }
  };
  log::ForEachEvent(paths.logs, [&](const log::EventView& e) {
    emit_until(e.timestamp, false);
    if (*e.channel == channels::kTrackingBodies) {
      if (!DecodeAndValidate<tracking_bodies_t>(e.data, e.size, {}, &bodies).empty()) {
        ++out.rejected;
      } else if (auto X = HeadPose(bodies)) {
        X_WHd = X;
        ++out.head_poses;
      }
    } else if (*e.channel == channels::kRemoteState) {
      if (!DecodeAndValidate(e.data, e.size, validate_state, &candidate).empty()) {
        ++out.rejected;
      } else {
        std::swap(state, candidate);
        have_state = true;
        ++out.remote_states;
      }
    }
    return true;
  });
  emit_until(last_us, true);
  writer.release();
  out.frames = next;
  if (out.head_poses == 0)
    throw std::runtime_error(paths.log + ": no TRACKING_BODIES message with an operator_head pose (was " +
                             "tp-tracking running and its body roles set, config/tracking.yaml?)");
  return out;
}

}  // namespace tp::hmd
