// tp-hmd-view: what the operator sees in the head-mounted display, live (headless, or in a window
// with --window) or rendered from a recorded session into a video (--session). See README.md.
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <memory>

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/config/config.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "tools/hmd_view/hmd_view_node.hpp"
#include "tools/hmd_view/session_video.hpp"
#include "tools/log/log_io.hpp"
#include "tools/report/live.hpp"

namespace {

struct Options {
  std::string config_path = tp::hmd::DefaultHeadViewConfigFile(), session, out, frame_png, snapshot;
  bool window = false;
  double seconds = 0;
};

void AddOptions(CLI::App& app, Options* o) {
  app.add_option("--config", o->config_path, "config file (see config/hmd_view.yaml)")->check(CLI::ExistingFile);
  app.add_flag("--window", o->window, "live: show the view in a window (needs a display)");
  app.add_option("--seconds", o->seconds, "live: stop after this long [s] (0: on SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--snapshot", o->snapshot, "live: write the last frame to this PNG when stopping");
  app.add_option("--session", o->session, "render this session folder or .lcm log into --out instead of running live");
  app.add_option("--out", o->out, "with --session: the video to write (default SESSION/head_view.mp4)");
  app.add_option("--frame", o->frame_png, "with --session: also write the middle frame to this PNG");
}

// --session: the recorded session rendered into --out (and --frame).
int RenderSession(const Options& o, tp::hmd::HeadView& view) {
  const std::string out = o.out.empty() ? tp::log::ResolveSession(o.session).dir + "/head_view.mp4" : o.out;
  const tp::hmd::SessionVideo v = tp::hmd::RenderSessionVideo(
      view, o.session, out, o.frame_png,
      [](int64_t n, int64_t total) { spdlog::info("tp-hmd-view: frame {} of {}", n, total); });
  spdlog::info("tp-hmd-view: wrote {} ({} frames, {:.2f} s; {} before the first head pose, {} rejected messages)",
               v.path, v.frames, v.duration_s, v.frames_without_head, v.rejected);
  return 0;
}

// Live: a frame at rate_hz from the bus (in a window with --window) until stopped or --seconds;
// the last frame to --snapshot.
int RunLive(const Options& o, const tp::CommonOptions& options, const tp::hmd::HeadViewConfig& config,
            tp::hmd::HeadView& view) {
  std::string why;
  if (o.window && !tp::report::DisplayAvailable(&why)) throw std::runtime_error("tp-hmd-view --window: " + why);
  std::unique_ptr<tp::Bus> bus = tp::MakeLcmBus(options.lcm_url);
  tp::hmd::HmdViewNode node(*bus, view);
  const std::string title = "tp head-mounted view";
  if (o.window) cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
  const double start_s = tp::MonotonicSeconds();
  cv::Mat last;
  // The loop thread dispatches the bus at each frame (LoopConfig::dispatch); a late frame skips
  // the slots it missed.
  const tp::LoopStats loop_stats = tp::RunControlLoop(
      options, config.rate_hz,
      [&](const tp::LoopTick& tick, const tp::LoopStats& stats) {
        last = node.Step(tick.now_s, stats);
        if (o.window) {
          cv::imshow(title, last);
          const int key = cv::waitKey(1);
          if (key == 'q' || key == 27 || cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) < 1) tp::RequestStop();
        }
        if (o.seconds > 0 && tick.now_s - start_s >= o.seconds) tp::RequestStop();
      },
      nullptr, bus.get());
  node.Shutdown(tp::MonotonicSeconds(), loop_stats);
  if (!o.snapshot.empty() && !last.empty() && !cv::imwrite(o.snapshot, last))
    throw std::runtime_error("cannot write " + o.snapshot);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu_s = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                       1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  spdlog::info("tp-hmd-view: stopped after {} frames in {:.1f} s, CPU {:.1f} s", node.frames(),
               tp::MonotonicSeconds() - start_s, cpu_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "tp-hmd-view: the remote scene from the operator's tracked head (TRACKING_BODIES operator_head "
      "mapped into the remote world like the hands; REMOTE_STATE for the robot and objects), rendered "
      "off-screen with OpenGL through EGL (Mesa llvmpipe without a GPU). Live at rate_hz, headless "
      "unless --window; with --session, renders a recorded session into a video"};
  tp::CommonOptions options;
  tp::AddCommonOptions(app, &options);
  Options o;
  AddOptions(app, &o);
  return tp::RunMain(app, argc, argv, &options, [&]() -> int {
    const tp::hmd::HeadViewConfig config = tp::hmd::LoadHeadViewConfig(tp::ConfigNode::LoadFile(o.config_path));
    tp::hmd::HeadView view(config);
    spdlog::info("tp-hmd-view: {}x{} at {} Hz, {}", config.camera.width, config.camera.height,
                 config.rate_hz, view.renderer().description());
    if (!o.session.empty()) return RenderSession(o, view);
    return RunLive(o, options, config, view);
  });
}
