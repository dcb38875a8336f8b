// tp-spy: live table of every LCM channel (type from the fingerprint, rate, jitter, bandwidth, seq
// losses, age), the decoded latest message of one channel, or one JSON snapshot for scripts.
// A passive observer: it publishes nothing (no heartbeat), so running it never changes the system.
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <cstdio>
#include <string>
#include <vector>

#include "common/lcmreflect/schema.hpp"
#include "common/lcmreflect/stream.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/channels.hpp"
#include "common/runtime/cli.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/loop.hpp"
#include "tools/spy/monitor.hpp"

namespace {

// Raw keyboard input and an alternate-screen-free in-place redraw; restores the terminal on exit.
class Terminal {
 public:
  explicit Terminal(bool live) : live_(live) {
    if (!live_) return;
    if (isatty(STDIN_FILENO) && tcgetattr(STDIN_FILENO, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      keys_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    }
    std::fputs("\x1b[?25l\x1b[2J", stdout);  // hide cursor, clear once
  }
  ~Terminal() {
    if (keys_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
    if (live_) std::fputs("\x1b[?25h\n", stdout);
    std::fflush(stdout);
  }
  // A pressed key, or 0.
  char Key() {
    if (!keys_) return 0;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    char c = 0;
    if (poll(&p, 1, 0) > 0 && read(STDIN_FILENO, &c, 1) == 1) return c;
    return 0;
  }
  void Size(int* cols, int* rows) const {
    winsize ws{};
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
      *cols = ws.ws_col;
      *rows = ws.ws_row;
    } else {
      *cols = 0;
      *rows = 0;
    }
  }
  // Draws lines from the top-left corner, clearing what the previous frame left behind.
  void Draw(const std::vector<std::string>& lines, int rows) {
    std::string out = "\x1b[H";
    int n = 0;
    for (const auto& l : lines) {
      if (rows > 0 && n >= rows - 1) break;
      out += l;
      out += "\x1b[K\n";
      ++n;
    }
    out += "\x1b[J";
    std::fputs(out.c_str(), stdout);
    std::fflush(stdout);
  }

 private:
  bool live_;
  bool keys_ = false;
  termios saved_{};
};

struct Options {
  bool once = false;
  bool json = false;
  double window_s = 2.0;
  double refresh_s = 0.5;
  std::string decode;
  std::string sort = "channel";
  bool reverse = false;
  std::string channels = ".*";
  std::vector<std::string> types;
  bool all = false;
};

constexpr const char kHelpKeys[] =
    "keys: c channel  t type  r rate  j jitter  b bw  l lost  a age  n msgs  (again: reverse)  q quit";

// What one frame shows: the monitor's table or one channel's decoded message (JSON with --json),
// under a header line unless --once.
struct FrameSource {
  const Options& o;
  const tp::lcmreflect::TypeRegistry& types;
  tp::spy::TrafficMonitor& monitor;
  std::string url;
  double start = 0;
  bool live = false;

  // The frame's lines at `now`, cut to `cols` (0: no limit); `table.width` is set to cols.
  std::vector<std::string> Lines(double now, int cols, tp::spy::TableOptions& table) const {
    std::vector<std::string> lines;
    if (o.json) {
      lines.push_back(o.decode.empty()
                          ? tp::spy::SnapshotJson(monitor.Snapshot(now), url, o.window_s, now - start)
                          : tp::spy::DecodeJson(monitor, types, o.decode, now));
      return lines;
    }
    if (!o.once) {
      char head[256];
      std::snprintf(head, sizeof(head), "tp-spy  %s  window %.1f s  %.0f s", url.c_str(),
                    o.window_s, now - start);
      lines.push_back(head);
      if (live) lines.push_back(kHelpKeys);
      lines.push_back("");
    }
    if (o.decode.empty()) {
      table.width = cols;
      for (auto& l : tp::spy::TableLines(monitor.Snapshot(now), table)) lines.push_back(l);
    } else {
      for (auto& l : tp::spy::DecodeLines(monitor, types, o.decode, now)) {
        if (cols > 0 && static_cast<int>(l.size()) > cols) l.resize(cols);
        lines.push_back(l);
      }
    }
    return lines;
  }
};

// A sort key pressed: sorts by it (the same key again reverses); false for any other key.
bool ApplySortKey(char key, tp::spy::TableOptions& table) {
  static const std::pair<char, tp::spy::SortKey> kKeys[] = {
      {'c', tp::spy::SortKey::kChannel}, {'t', tp::spy::SortKey::kType},
      {'r', tp::spy::SortKey::kRate},    {'j', tp::spy::SortKey::kJitter},
      {'b', tp::spy::SortKey::kBandwidth}, {'l', tp::spy::SortKey::kLost},
      {'a', tp::spy::SortKey::kAge},     {'n', tp::spy::SortKey::kCount}};
  bool applied = false;
  for (const auto& [k, s] : kKeys) {
    if (key != k) continue;
    table.reverse = table.sort == s ? !table.reverse : false;
    table.sort = s;
    applied = true;
  }
  return applied;
}

// A frame in place on a terminal, else printed followed by an empty line.
void Show(const std::vector<std::string>& lines, bool live, Terminal& term) {
  if (live) {
    int cols, rows;
    term.Size(&cols, &rows);
    term.Draw(lines, rows);
  } else {
    for (const auto& l : lines) std::printf("%s\n", l.c_str());
    std::printf("\n");
    std::fflush(stdout);
  }
}

int Run(const Options& o, const tp::CommonOptions& common) {
  const auto types = tp::lcmreflect::TypeRegistry::BuiltinPlus(o.types);
  tp::spy::TableOptions table;
  table.sort = *tp::spy::ParseSortKey(o.sort);
  table.reverse = o.reverse;

  auto bus = tp::MakeLcmBus(common.lcm_url);
  tp::spy::TrafficMonitor monitor(types, o.window_s);
  bus->Subscribe(o.channels, [&](const std::string& channel, const void* data, int size, double t) {
    if (!o.all && tp::lcmreflect::IsBusSelfTestChannel(channel)) return;
    monitor.Add(channel, data, static_cast<size_t>(size), t);
  });

  const bool live = !o.once && isatty(STDOUT_FILENO);
  Terminal term(live);
  const double start = tp::MonotonicSeconds();
  const FrameSource source{o, types, monitor, bus->url(), start, live};
  auto frame = [&](double now) {
    int cols = 0, rows = 0;
    if (live) term.Size(&cols, &rows);
    return source.Lines(now, cols, table);
  };
  double next_draw = start;
  while (!tp::StopRequested()) {
    const double now = tp::MonotonicSeconds();
    if (o.once && now - start >= o.window_s) break;
    if (!o.once && now >= next_draw) {
      Show(frame(now), live, term);
      next_draw = std::max(next_draw + o.refresh_s, now);
    }
    const double until = o.once ? start + o.window_s : next_draw;
    const int timeout_ms = static_cast<int>(std::clamp((until - now) * 1e3, 0.0, 50.0));
    if (bus->Handle(timeout_ms) < 0 && errno != EINTR)  // EINTR: Ctrl-C, a terminal resize
      throw std::runtime_error("LCM receive failed on " + bus->url());
    if (const char key = term.Key()) {
      if (key == 'q') break;
      if (ApplySortKey(key, table)) next_draw = 0;  // redraw now
    }
  }
  if (o.once) {
    const double now = tp::MonotonicSeconds();
    for (const auto& l : frame(now)) std::printf("%s\n", l.c_str());
    if (!o.decode.empty() && !monitor.LatestOf(o.decode)) {
      std::fprintf(stderr, "tp-spy: no message on %s within %.1f s\n", o.decode.c_str(), o.window_s);
      return 2;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "tp-spy: live table of every LCM channel (type, rate, jitter, bandwidth, lost, age);\n"
      "--decode CHANNEL shows the latest message's fields; --once --json prints one snapshot."};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  Options o;
  app.add_flag("--once", o.once, "collect for --window seconds, print once and exit");
  app.add_flag("--json", o.json, "print JSON instead of a table (with --once: one document)");
  app.add_option("--window", o.window_s, "seconds over which rate, jitter and bandwidth are measured")
      ->check(CLI::Range(0.05, 600.0));
  app.add_option("--refresh", o.refresh_s, "seconds between redraws (live mode)")
      ->check(CLI::Range(0.05, 60.0));
  app.add_option("--decode", o.decode, "show the decoded fields of the latest message on CHANNEL");
  app.add_option("--sort", o.sort, "sort column: channel type rate jitter bw lost age count")
      ->check(CLI::IsMember({"channel", "type", "rate", "jitter", "bw", "lost", "age", "count"}));
  app.add_flag("--reverse", o.reverse, "reverse the sort order");
  app.add_option("--channels", o.channels, "only channels matching this regex (LCM syntax)");
  app.add_option("--types", o.types, "extra .lcm files or folders to decode (replace built-in types "
                                     "of the same name)");
  app.add_flag("--all", o.all, "also show the bus self-test channels (LCM_SELF_TEST, TP_SELFTEST_*)");
  bool lanes = false;
  app.add_flag("--lanes", lanes,
               "print each lane's channel and plain LCM URL for --lcm-url (lanes=1) and exit");
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (!lanes) return Run(o, common);
    for (const auto& [channel, url] : tp::LaneUrls(common.lcm_url))
      std::printf("%s %s\n", channel.c_str(), url.c_str());
    return 0;
  });
}
