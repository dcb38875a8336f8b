#pragma once
// head_view.mp4: what the operator saw during a recorded session, rendered after the run from the
// log (TRACKING_BODIES' operator_head and REMOTE_STATE), one frame every 1 / rate_hz of the log's
// receive times from its first event to its last: floor(duration x rate) + 1 frames. Each frame
// shows the latest valid head pose and REMOTE_STATE at or before its time; frames before the first
// head pose say so.
#include <cstdint>
#include <functional>
#include <string>

#include "tools/hmd_view/head_view.hpp"

namespace tp::hmd {

struct SessionVideo {
  std::string path;             // the video written
  std::string frame_png;        // the still picture ("" when none was asked for)
  int64_t frames = 0;
  double duration_s = 0;        // last event - first event of the log [s]
  int64_t frames_without_head = 0;  // frames before the first operator_head pose
  int64_t head_poses = 0;       // TRACKING_BODIES messages with a valid head pose
  int64_t remote_states = 0;    // valid REMOTE_STATE messages
  int64_t rejected = 0;         // messages of either channel that failed decoding or validation
};

// Renders `session` (a session folder or .lcm log) into out_mp4 with `view`. frame_png: where to
// write the frame at the middle of the session ("": none). progress(frame, of) is called now and
// then. Throws std::runtime_error naming the file when the log cannot be read, holds no
// TRACKING_BODIES with a head pose, or the video cannot be written (codec missing).
SessionVideo RenderSessionVideo(HeadView& view, const std::string& session, const std::string& out_mp4,
                                const std::string& frame_png = "",
                                const std::function<void(int64_t, int64_t)>& progress = {});

}  // namespace tp::hmd
