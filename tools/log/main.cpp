// tp-log: record, replay, inspect and export sessions (LCM event logs with a manifest).
//
// Recording uses the LCM log API in-process rather than lcm-logger as a child: each event is
// flushed before the next is taken (SIGKILL-safe, lcm-logger flushes on a 100 ms timer), the
// manifest, channel filter, bus self-test and heartbeat live in one process, and the timestamps
// come from one monotonic clock (anchored to the wall clock at start), so replays keep their
// timing across wall-clock steps. The files are standard LCM logs: lcm-logplayer plays them.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/lcmreflect/schema.hpp"
#include "common/lcmreflect/stream.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/loop.hpp"
#include "common/runtime/node.hpp"
#include "tools/log/export.hpp"
#include "tools/log/info.hpp"
#include "tools/log/log_io.hpp"
#include "tools/log/recorder.hpp"
#include "tools/log/replay.hpp"
#include "tools/log/session.hpp"
#include "tp/estop_t.hpp"

namespace {

namespace fs = std::filesystem;
using tp::log::Manifest;

struct RecordOptions {
  std::string name;
  std::string channels = ".*";
  std::string dir;
  std::string stack;
  std::vector<std::string> configs;
  double duration_s = 0;
  double split_mb = 0;
  std::string note;
};

// The file names of the recorder's parts, for the manifest.
std::vector<std::string> PartNames(const tp::log::Recorder& rec) {
  std::vector<std::string> names;
  for (const auto& p : rec.parts()) names.push_back(fs::path(p).filename().string());
  return names;
}

std::string DefaultSessionsDir() {
  const char* d = std::getenv("TP_SESSIONS_DIR");
  return d && *d ? d : "sessions";
}

std::string Mb(int64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f MB", static_cast<double>(bytes) / 1e6);
  return b;
}

// The files of --stack: the stack file with the files it extends, and the files its commands name.
struct StackFiles {
  std::vector<std::string> chain, configs;
};

// Everything of `o` that can fail on bad input, checked before the session folder exists.
StackFiles CheckRecordInputs(const RecordOptions& o) {
  StackFiles stack;
  if (!o.stack.empty()) {
    stack.chain = tp::log::StackChain(o.stack);
    stack.configs = tp::log::StackCommandFiles(o.stack);
  }
  for (const auto& c : o.configs)
    if (!fs::is_regular_file(c)) throw std::runtime_error("--config " + c + ": no such file");
  tp::log::ChannelFilter check(o.channels);  // throws on a bad regex
  return stack;
}

// The manifest of a recording that starts now, with the stack and config files copied into `folder`.
Manifest StartManifest(const RecordOptions& o, const StackFiles& stack, const std::string& folder,
                       const std::string& lcm_url, std::vector<std::string> argv, int64_t start_utime) {
  Manifest m;
  m.session = fs::path(folder).filename().string();
  m.tool_version = tp::Version();
  m.host = tp::log::HostName();
  m.user = tp::log::UserName();
  m.lcm_url = lcm_url;
  m.channels = o.channels;
  m.command_line = std::move(argv);
  m.git_revision = tp::log::GitRevision(tp::log::SourceRoot(), &m.git_dirty);
  m.start_utime = start_utime;
  m.note = o.note;
  for (const auto& f : stack.chain) m.stack.push_back(tp::log::CopyIntoSession(folder, "stack", f));
  std::vector<std::string> configs = o.configs;
  for (const auto& f : stack.configs)
    if (std::find(configs.begin(), configs.end(), f) == configs.end()) configs.push_back(f);
  for (const auto& f : configs) m.configs.push_back(tp::log::CopyIntoSession(folder, "config", f));
  return m;
}

// A session being recorded: its folder, manifest (rewritten as it grows) and log.
struct Recording {
  std::string folder, manifest_path;
  Manifest m;
  tp::log::Recorder& rec;
  double start_mono = 0;
  bool write_failed = false;

  // The counts of the log into the manifest, written; false (and said) if that fails.
  bool WriteManifest(const char* what) {
    m.events = rec.events();
    m.bytes = rec.bytes();
    m.logs = PartNames(rec);
    try {
      tp::log::WriteManifest(manifest_path, m);
      return true;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tp-log: error: %s%s\n", what, e.what());
      return false;
    }
  }
};

// Handles the bus until Ctrl-C, --duration or a failed write: heartbeat, a status line, and the
// manifest every 5 s (keeps the counts of a killed recorder close).
void RecordUntilStopped(const RecordOptions& o, tp::Bus& bus, Recording& r) {
  tp::HeartbeatPublisher heartbeat(bus, "tp-log-record");
  const std::string recording = "";
  tp::Lifecycle life;  // a recorder is stopped by nothing: configured, then active
  life.Configure(recording);
  life.Activate(recording);
  const bool tty = isatty(STDERR_FILENO);
  std::fprintf(stderr, "tp-log: recording %s on %s (channels \"%s\"), Ctrl-C stops\n", r.folder.c_str(),
               bus.url().c_str(), o.channels.c_str());
  double next_status = r.start_mono + 1.0, next_manifest = r.start_mono + 5.0;
  while (!tp::StopRequested() && !r.write_failed) {
    const double now = tp::MonotonicSeconds();
    if (o.duration_s > 0 && now - r.start_mono >= o.duration_s) break;
    if (bus.Handle(50) < 0 && errno != EINTR)  // EINTR: a signal (Ctrl-C is seen next turn)
      throw std::runtime_error("LCM receive failed on " + bus.url());
    tp::RxCounters rx;
    rx.accepted = r.rec.events();
    rx.rejected = r.rec.write_errors();
    heartbeat.Update(now, life.heartbeat_state(), life.reason(), tp::LoopStats{}, rx, 0, 0);
    if (now >= next_status) {
      next_status = now + (tty ? 1.0 : 10.0);
      std::fprintf(stderr, tty ? "\r%s: %lld events, %zu channels, %s, %.0f s   " : "%s: %lld events, %zu channels, %s, %.0f s\n",
                   r.m.session.c_str(), static_cast<long long>(r.rec.events()), r.rec.per_channel().size(),
                   Mb(r.rec.bytes()).c_str(), now - r.start_mono);
    }
    if (now >= next_manifest) {
      next_manifest = now + 5.0;
      if (!r.WriteManifest("")) r.write_failed = true;
    }
  }
  // The last heartbeat, at once: deactivated (a recorder moves nothing: no stop before).
  static const std::string kShutdown = "shut down: recording closed";
  life.Deactivate(kShutdown);
  tp::RxCounters rx;
  rx.accepted = r.rec.events();
  rx.rejected = r.rec.write_errors();
  heartbeat.PublishOnNextUpdate();
  heartbeat.Update(tp::MonotonicSeconds(), life.heartbeat_state(), life.reason(), tp::LoopStats{}, rx, 0, 0);
}

// The final manifest and the summary; 1 if a write failed (the log then ends with its last
// complete event).
int FinishRecording(Recording& r) {
  r.m.end_utime = tp::NowUtime();
  r.m.clean_stop = !r.write_failed;
  // The log itself is complete up to its last event even when this fails.
  if (!r.WriteManifest("the final manifest was not written: ")) r.write_failed = true;
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");  // ends the status line
  const tp::log::Recorder& rec = r.rec;
  std::fprintf(stderr, "tp-log: recorded %lld events on %zu channels (%s) in %.1f s into %s (%zu file%s)\n",
               static_cast<long long>(rec.events()), rec.per_channel().size(), Mb(rec.bytes()).c_str(),
               tp::MonotonicSeconds() - r.start_mono, r.folder.c_str(), rec.parts().size(),
               rec.parts().size() == 1 ? "" : "s");
  std::printf("%s\n", r.folder.c_str());
  if (r.write_failed) {
    std::fprintf(stderr, "tp-log: error: recording stopped: cannot write %s (disk full?); it holds "
                         "every complete event written (%lld) and ends with the last of them\n",
                 rec.path().c_str(), static_cast<long long>(rec.events()));
    return 1;
  }
  return 0;
}

int Record(const RecordOptions& o, const tp::CommonOptions& common, std::vector<std::string> argv) {
  const StackFiles stack = CheckRecordInputs(o);
  auto bus = tp::MakeLcmBus(common.lcm_url);
  // --rt-priority: receive times stay accurate on a loaded machine (the recorder only sleeps in poll).
  if (common.rt_priority > 0) tp::TryEnableRealtime(common.rt_priority, false);
  const int64_t start_utime = tp::NowUtime();
  const double start_mono = tp::MonotonicSeconds();
  const std::string folder =
      tp::log::CreateSessionFolder(o.dir.empty() ? DefaultSessionsDir() : o.dir, o.name, start_utime);
  Manifest m = StartManifest(o, stack, folder, bus->url(), std::move(argv), start_utime);
  const std::string manifest_path = (fs::path(folder) / tp::log::kManifestFileName).string();
  tp::log::WriteManifest(manifest_path, m);

  tp::log::Recorder rec((fs::path(folder) / tp::log::kLogFileName).string(),
                        static_cast<int64_t>(std::llround(o.split_mb * 1e6)));
  Recording r{folder, manifest_path, std::move(m), rec, start_mono};
  bus->Subscribe(o.channels, [&](const std::string& channel, const void* data, int size, double t) {
    if (tp::lcmreflect::IsBusSelfTestChannel(channel) || r.write_failed) return;
    const int64_t utime = start_utime + static_cast<int64_t>(std::llround((t - start_mono) * 1e6));
    if (!rec.Write(channel, data, size, utime)) r.write_failed = true;
  });
  RecordUntilStopped(o, *bus, r);
  return FinishRecording(r);
}

void SleepUntil(double t_s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_s);
  ts.tv_nsec = static_cast<long>((t_s - static_cast<double>(ts.tv_sec)) * 1e9);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

std::string ProgressBar(double fraction, int width) {
  const int n = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  return "[" + std::string(n, '#') + std::string(width - n, '.') + "]";
}

// The replay's progress on stderr: a bar redrawn at most every 0.1 s on a terminal, a line per
// tenth of the log otherwise, nothing when quiet.
class ProgressPrinter {
 public:
  ProgressPrinter(const tp::log::ReplayPlan& plan, const tp::log::ReplayOptions& o, bool quiet)
      : plan_(plan), o_(o), quiet_(quiet), tty_(isatty(STDERR_FILENO) && !quiet) {}

  bool tty() const { return tty_; }
  void NewPass() { last_decile_ = 0; }

  void Draw(const tp::log::ReplayProgress& progress, bool force) {
    const double now = tp::MonotonicSeconds();
    if (quiet_ || (!force && now < next_draw_)) return;
    next_draw_ = now + 0.1;
    const double frac = plan_.duration_s() > 0 ? progress.played_s / plan_.duration_s()
                                               : static_cast<double>(progress.events) / plan_.events;
    if (tty_) {
      std::fprintf(stderr, "\r%s %6.1f/%.1f s  x%g  %lld/%lld events%s   ", ProgressBar(frac, 30).c_str(),
                   progress.played_s, plan_.duration_s(), o_.speed, static_cast<long long>(progress.events),
                   static_cast<long long>(plan_.events),
                   o_.loop ? (" pass " + std::to_string(progress.pass)).c_str() : "");
    } else if (static_cast<int>(frac * 10) > last_decile_ || force) {
      last_decile_ = static_cast<int>(frac * 10);
      std::fprintf(stderr, "tp-log: %3.0f%%  %.1f/%.1f s  %lld events\n", 100 * frac,
                   progress.played_s, plan_.duration_s(), static_cast<long long>(progress.events));
    }
  }

 private:
  const tp::log::ReplayPlan& plan_;
  const tp::log::ReplayOptions& o_;
  const bool quiet_, tty_;
  double next_draw_ = 0;
  int last_decile_ = 0;
};

// A live e-stop (someone else's) seen on the bus: it stops the replay, whose messages may be what
// is driving things.
struct LiveEstop {
  std::atomic<bool> engaged{false};
  std::string by;  // "source: reason"

  void Watch(tp::Bus& bus) {
    bus.Subscribe("TP_ESTOP", [this](const std::string&, const void* data, int size, double) {
      tp::estop_t e;
      if (e.decode(data, 0, size) == size && e.engaged) {
        by = e.source + ": " + e.reason;
        engaged.store(true);
      }
    });
  }
};

// The player's wait for an event due at `due` (monotonic): handles the bus meanwhile (TP_ESTOP
// at least every 20 ms, even in dense stretches) and redraws; false on a stop signal or a live
// e-stop.
std::function<bool(double)> WaitUntil(tp::Bus& bus, const LiveEstop& estop, std::function<void()> draw) {
  return [&bus, &estop, draw = std::move(draw), next_poll = 0.0](double due) mutable {
    while (true) {
      if (tp::StopRequested() || estop.engaged.load()) return false;
      const double now = tp::MonotonicSeconds();
      const double left = due - now;
      if (now >= next_poll) {
        next_poll = now + 0.02;
        bus.Handle(0);
        continue;
      }
      if (left <= 0) return true;
      if (left > 0.005) {
        bus.Handle(static_cast<int>(std::min(left - 0.003, 0.1) * 1e3));
        draw();
      } else {
        SleepUntil(due);
        return !tp::StopRequested();
      }
    }
  };
}

int Replay(const std::string& session, const tp::log::ReplayOptions& o,
           const tp::CommonOptions& common, bool quiet) {
  const auto paths = tp::log::ResolveSession(session);
  const tp::log::ReplayPlan plan = tp::log::PlanReplay(paths.logs, o);
  if (plan.events == 0) throw std::runtime_error(paths.log + ": no event matches the selection");
  auto bus = tp::MakeLcmBus(common.lcm_url);
  // --rt-priority: messages leave on time even on a loaded machine (the player only sleeps).
  if (common.rt_priority > 0) tp::TryEnableRealtime(common.rt_priority, false);
  LiveEstop estop;
  if (!o.with_estop) estop.Watch(*bus);
  const double total_s = plan.duration_s() / o.speed;
  if (!quiet)
    std::fprintf(stderr, "tp-log: replaying %s: %lld events, %.1f s of log at x%g on %s%s\n",
                 paths.log.c_str(), static_cast<long long>(plan.events), plan.duration_s(), o.speed,
                 bus->url().c_str(), o.loop ? ", looping" : "");
  tp::log::ReplayProgress progress;
  ProgressPrinter printer(plan, o, quiet);
  int64_t errors = 0;
  const auto wait_until = WaitUntil(*bus, estop, [&] { printer.Draw(progress, false); });
  auto publish = [&](const tp::log::EventView& e) {
    const bool ok = bus->Publish(*e.channel, e.data, e.size);
    printer.Draw(progress, false);
    return ok;
  };
  const double started = tp::MonotonicSeconds();
  bool completed = true;
  int64_t published = 0;
  do {
    printer.NewPass();
    completed = tp::log::PlayOnce(paths.logs, o, plan, tp::MonotonicSeconds(), wait_until, publish,
                                  &progress, &errors);
    published += progress.events;
    printer.Draw(progress, true);
    ++progress.pass;
  } while (o.loop && completed);
  if (printer.tty()) std::fprintf(stderr, "\n");
  if (!quiet)
    std::fprintf(stderr, "tp-log: replayed %lld events in %.1f s (%.1f s expected per pass)%s\n",
                 static_cast<long long>(published), tp::MonotonicSeconds() - started, total_s,
                 errors ? (", " + std::to_string(errors) + " publish errors").c_str() : "");
  if (estop.engaged.load()) {
    std::fprintf(stderr, "tp-log: replay stopped: TP_ESTOP engaged (%s)\n", estop.by.c_str());
    return 3;
  }
  return errors ? 1 : 0;
}

CLI::App* AddRecord(CLI::App& app, RecordOptions* rec) {
  auto* record = app.add_subcommand("record", "record a session folder <dir>/<name>/");
  record->add_option("--name", rec->name, "session folder name (default: start time YYYYmmdd-HHMMSS)");
  record->add_option("--channels", rec->channels, "record only channels matching this regex");
  record->add_option("--dir", rec->dir, "folder of sessions (default: $TP_SESSIONS_DIR or ./sessions)");
  record->add_option("--stack", rec->stack, "stack file in use: copied with the files it extends and "
                                            "the files its commands name");
  record->add_option("--config", rec->configs, "config files in use, copied into the session")->expected(1, -1);
  record->add_option("--duration", rec->duration_s, "stop after this many seconds (0: at Ctrl-C)")
      ->check(CLI::Range(0.0, 1e7));
  record->add_option("--note", rec->note, "free text stored in the manifest");
  record->add_option("--split-mb", rec->split_mb, "write the log in parts of at most this many MB "
                                                  "(log.lcm, log.001.lcm, ...; 0: one file)")
      ->check(CLI::Range(0.0, 1e7));
  return record;
}

CLI::App* AddReplay(CLI::App& app, std::string* session, tp::log::ReplayOptions* rep, bool* quiet) {
  auto* replay = app.add_subcommand("replay", "play a session back on the bus");
  replay->add_option("session", *session, "session folder or .lcm file")->required();
  replay->add_option("--speed", rep->speed, "playback speed factor (> 0)")->check(CLI::PositiveNumber);
  replay->add_option("--channels", rep->channels, "replay only channels matching this regex");
  replay->add_option("--start", rep->start_s, "begin this many seconds after the log's first event")
      ->check(CLI::NonNegativeNumber);
  replay->add_option("--end", rep->end_s, "end this many seconds after the log's first event")
      ->check(CLI::NonNegativeNumber);
  replay->add_flag("--loop", rep->loop, "start over at the end until stopped");
  replay->add_flag("--with-estop", rep->with_estop,
                   "also replay the recorded e-stops that engage (never a release), and do not stop on live e-stops");
  replay->add_flag("--quiet", *quiet, "no progress output");
  return replay;
}

// tp-log export: one CSV file per decodable channel matching `channels`; 1 if none was written.
int Export(const std::string& session, const tp::lcmreflect::TypeRegistry& registry,
           const std::string& channels, const std::string& csv_dir) {
  tp::log::ChannelFilter filter(channels);
  const auto paths = tp::log::ResolveSession(session);
  const auto r = tp::log::ExportCsv(paths.logs, registry, filter, csv_dir);
  for (const auto& w : r.warnings) std::fprintf(stderr, "tp-log: warning: %s\n", w.c_str());
  for (const auto& f : r.files)
    std::printf("%s  %lld rows  (%s)\n", f.path.c_str(), static_cast<long long>(f.rows),
                f.channel.c_str());
  if (r.files.empty()) {
    std::fprintf(stderr, "tp-log: nothing exported (no decodable channel matches \"%s\")\n",
                 channels.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tp-log: record, replay, inspect and export sessions (LCM logs + manifest)"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  app.require_subcommand(1);
  app.fallthrough();
  std::vector<std::string> types;

  RecordOptions rec;
  auto* record = AddRecord(app, &rec);
  std::string session;
  tp::log::ReplayOptions rep;
  bool quiet = false;
  auto* replay = AddReplay(app, &session, &rep, &quiet);

  bool json = false;
  auto* info = app.add_subcommand("info", "channels, types, counts, rates, duration, seq gaps");
  info->add_option("session", session, "session folder or .lcm file")->required();
  info->add_flag("--json", json, "print JSON");
  info->add_option("--types", types, "extra .lcm files or folders");

  std::string csv_dir, export_channels = ".*";
  auto* exp = app.add_subcommand("export", "decoded fields to one CSV file per channel");
  exp->add_option("session", session, "session folder or .lcm file")->required();
  exp->add_option("--channels", export_channels, "export only channels matching this regex");
  exp->add_option("--csv", csv_dir, "output folder")->required();
  exp->add_option("--types", types, "extra .lcm files or folders");

  const std::vector<std::string> args(argv, argv + argc);
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (*record) return Record(rec, common, args);
    if (*replay) return Replay(session, rep, common, quiet);
    const auto registry = tp::lcmreflect::TypeRegistry::BuiltinPlus(types);
    if (*info) {
      const auto i = tp::log::ComputeInfo(tp::log::ResolveSession(session), registry);
      std::printf("%s\n", json ? tp::log::InfoJson(i).c_str() : tp::log::InfoText(i).c_str());
      return 0;
    }
    return Export(session, registry, export_channels, csv_dir);
  });
}
