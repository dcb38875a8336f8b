#include "tools/log/info.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/stream.hpp"
#include "common/lcmreflect/value.hpp"

namespace tp::log {

namespace lr = tp::lcmreflect;

namespace {

struct Accumulator {
  ChannelInfo info;
  lr::StreamTracker stream;
};

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

}  // namespace

LogInfo ComputeInfo(const SessionPaths& paths, const lr::TypeRegistry& types) {
  LogInfo info;
  info.paths = paths;
  if (std::filesystem::exists(paths.manifest)) info.manifest = ReadManifest(paths.manifest);
  std::map<std::string, Accumulator> acc;
  const ReadSummary s = ForEachEvent(paths.logs, [&](const EventView& e) {
    if (info.events == 0) info.first_utime = e.timestamp;
    info.last_utime = std::max(info.last_utime, e.timestamp);
    ++info.events;
    Accumulator& a = acc[*e.channel];
    ChannelInfo& c = a.info;
    if (c.count == 0) {
      c.channel = *e.channel;
      c.first_utime = e.timestamp;
    } else {
      const double gap = 1e-6 * static_cast<double>(e.timestamp - c.last_utime);
      if (gap > c.max_gap_s) {
        c.max_gap_s = gap;
        c.max_gap_at_s = 1e-6 * static_cast<double>(c.last_utime - info.first_utime);
      }
    }
    c.last_utime = e.timestamp;
    ++c.count;
    c.bytes += e.size;
    if (a.stream.Add(types, e.data, static_cast<size_t>(e.size))) {
      const std::string name = a.stream.type() ? a.stream.type()->full_name
                                               : "unknown " + lr::FingerprintHex(a.stream.fingerprint());
      if (std::find(c.types.begin(), c.types.end(), name) == c.types.end()) c.types.push_back(name);
    }
    return true;
  });
  info.file_bytes = s.file_bytes;
  info.trailing_bytes = s.trailing_bytes();
  info.duration_s = 1e-6 * static_cast<double>(info.last_utime - info.first_utime);
  for (auto& [name, a] : acc) {
    ChannelInfo& c = a.info;
    c.lost = a.stream.lost();
    c.reordered = a.stream.reordered();
    c.errors = a.stream.errors();
    const double span = 1e-6 * static_cast<double>(c.last_utime - c.first_utime);
    c.rate_hz = c.count >= 2 && span > 0 ? static_cast<double>(c.count - 1) / span : 0;
    info.channels.push_back(std::move(c));
  }
  return info;
}

std::string InfoText(const LogInfo& info) {
  std::ostringstream o;
  o << "session   " << info.paths.dir << "\n";
  o << "log       " << info.paths.log << "  (" << Fmt("%.1f", info.file_bytes / 1e6) << " MB";
  if (info.paths.logs.size() > 1) o << " in " << info.paths.logs.size() << " files, to " << info.paths.logs.back();
  o << ")\n";
  if (info.manifest) {
    const Manifest& m = *info.manifest;
    o << "recorded  " << IsoTime(m.start_utime) << " on " << m.host << " by " << m.user << ", "
      << m.lcm_url << ", channels \"" << m.channels << "\"\n";
    o << "git       " << m.git_revision << (m.git_dirty ? " (with uncommitted changes)" : "") << "\n";
    o << "stopped   "
      << (m.clean_stop ? "cleanly at " + IsoTime(m.end_utime)
                       : std::string("not cleanly (recorder killed or still running)"))
      << "\n";
    for (const auto& f : m.stack) o << "stack     " << f.copy << "  (from " << f.source << ")\n";
    for (const auto& f : m.configs) o << "config    " << f.copy << "  (from " << f.source << ")\n";
    if (!m.note.empty()) o << "note      " << m.note << "\n";
  }
  o << "events    " << info.events << " over " << Fmt("%.3f", info.duration_s) << " s";
  if (info.events) o << ", from " << IsoTime(info.first_utime);
  o << "\n";
  if (info.trailing_bytes > 0)
    o << "tail      " << info.trailing_bytes
      << " byte(s) after the last complete event (recorder killed mid-write?), ignored\n";
  size_t cw = 7, tw = 4;
  for (const auto& c : info.channels) {
    cw = std::max(cw, c.channel.size());
    std::string t;
    for (const auto& x : c.types) t += (t.empty() ? "" : ",") + x;
    tw = std::max(tw, t.size());
  }
  char line[512];
  std::snprintf(line, sizeof(line), "\n%-*s  %-*s  %9s  %9s  %8s  %8s  %9s  %6s\n",
                static_cast<int>(cw), "CHANNEL", static_cast<int>(tw), "TYPE", "MSGS", "RATE Hz",
                "LOST", "REORDER", "MAXGAP s", "ERR");
  o << line;
  for (const auto& c : info.channels) {
    std::string t;
    for (const auto& x : c.types) t += (t.empty() ? "" : ",") + x;
    std::snprintf(line, sizeof(line), "%-*s  %-*s  %9lld  %9.2f  %8lld  %8lld  %9.3f  %6lld\n",
                  static_cast<int>(cw), c.channel.c_str(), static_cast<int>(tw), t.c_str(),
                  static_cast<long long>(c.count), c.rate_hz, static_cast<long long>(c.lost),
                  static_cast<long long>(c.reordered), c.max_gap_s,
                  static_cast<long long>(c.errors));
    o << line;
  }
  return o.str();
}

std::string InfoJson(const LogInfo& info) {
  std::ostringstream o;
  o << "{\"session\":" << lr::JsonQuote(info.paths.dir) << ",\"log\":" << lr::JsonQuote(info.paths.log)
    << ",\"logs\":[";
  for (size_t i = 0; i < info.paths.logs.size(); ++i) o << (i ? "," : "") << lr::JsonQuote(info.paths.logs[i]);
  o << "]"
    << ",\"events\":" << info.events << ",\"first_utime\":" << info.first_utime
    << ",\"last_utime\":" << info.last_utime << ",\"duration_s\":" << lr::JsonNumber(info.duration_s)
    << ",\"file_bytes\":" << info.file_bytes << ",\"trailing_bytes\":" << info.trailing_bytes;
  if (info.manifest) {
    const Manifest& m = *info.manifest;
    o << ",\"manifest\":{\"session\":" << lr::JsonQuote(m.session)
      << ",\"host\":" << lr::JsonQuote(m.host) << ",\"user\":" << lr::JsonQuote(m.user)
      << ",\"start_utime\":" << m.start_utime << ",\"end_utime\":" << m.end_utime
      << ",\"clean_stop\":" << (m.clean_stop ? "true" : "false")
      << ",\"lcm_url\":" << lr::JsonQuote(m.lcm_url) << ",\"channels\":" << lr::JsonQuote(m.channels)
      << ",\"git_revision\":" << lr::JsonQuote(m.git_revision)
      << ",\"git_dirty\":" << (m.git_dirty ? "true" : "false") << ",\"tool_version\":"
      << lr::JsonQuote(m.tool_version) << "}";
  }
  o << ",\"channels\":[";
  for (size_t k = 0; k < info.channels.size(); ++k) {
    const ChannelInfo& c = info.channels[k];
    o << (k ? "," : "") << "{\"channel\":" << lr::JsonQuote(c.channel) << ",\"types\":[";
    for (size_t t = 0; t < c.types.size(); ++t) o << (t ? "," : "") << lr::JsonQuote(c.types[t]);
    o << "],\"count\":" << c.count << ",\"bytes\":" << c.bytes << ",\"first_utime\":" << c.first_utime
      << ",\"last_utime\":" << c.last_utime << ",\"rate_hz\":" << lr::JsonNumber(c.rate_hz)
      << ",\"max_gap_s\":" << lr::JsonNumber(c.max_gap_s)
      << ",\"max_gap_at_s\":" << lr::JsonNumber(c.max_gap_at_s) << ",\"lost\":" << c.lost
      << ",\"reordered\":" << c.reordered << ",\"errors\":" << c.errors << "}";
  }
  o << "]}";
  return o.str();
}

}  // namespace tp::log
