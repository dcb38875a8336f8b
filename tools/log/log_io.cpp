#include "tools/log/log_io.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace tp::log {

namespace fs = std::filesystem;

SessionPaths ResolveSession(const std::string& session) {
  SessionPaths p;
  std::error_code ec;
  if (fs::is_directory(session, ec)) {
    p.dir = session;
    const fs::path log = fs::path(session) / kLogFileName;
    if (fs::is_regular_file(log, ec)) {
      p.log = log.string();
      p.logs = FindLogParts(p.log);
    } else {
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(session, ec))
        if (e.path().extension() == ".lcm" && e.is_regular_file()) found.push_back(e.path());
      if (found.size() != 1)
        throw std::runtime_error(session + ": not a session folder (no " + kLogFileName +
                                 (found.empty() ? " and no *.lcm file)" : ", several *.lcm files)"));
      p.log = found[0].string();
      p.logs = {p.log};
    }
  } else if (fs::is_regular_file(session, ec)) {
    p.log = session;
    p.logs = {p.log};
    p.dir = fs::path(session).parent_path().string();
    if (p.dir.empty()) p.dir = ".";
  } else {
    throw std::runtime_error(session + ": no such session folder or log file");
  }
  p.manifest = (fs::path(p.dir) / kManifestFileName).string();
  return p;
}

ChannelFilter::ChannelFilter(const std::string& regex) : text_(regex) {
  try {
    regex_ = std::regex(regex, std::regex::ECMAScript | std::regex::optimize);
  } catch (const std::regex_error& e) {
    throw std::runtime_error("bad channel regex '" + regex + "': " + e.what());
  }
}

bool ChannelFilter::Matches(const std::string& channel) {
  auto it = cache_.find(channel);
  if (it != cache_.end()) return it->second;
  const bool m = std::regex_match(channel, regex_);
  cache_.emplace(channel, m);
  return m;
}

ReadSummary ForEachEvent(const std::string& log_path,
                         const std::function<bool(const EventView&)>& fn) {
  std::error_code ec;
  ReadSummary s;
  s.file_bytes = static_cast<int64_t>(fs::file_size(log_path, ec));
  if (ec) throw std::runtime_error(log_path + ": " + ec.message());
  lcm::LogFile file(log_path, "r");
  if (!file.good()) throw std::runtime_error(log_path + ": cannot open as an LCM log");
  while (const lcm::LogEvent* e = file.readNextEvent()) {
    EventView v;
    v.eventnum = e->eventnum;
    v.timestamp = e->timestamp;
    v.channel = &e->channel;
    v.data = static_cast<const uint8_t*>(e->data);
    v.size = e->datalen;
    ++s.events;
    // Sync word, event number, timestamp, channel length, data length, channel, data. (ftell is
    // no use here: the LCM reader reads ahead.)
    s.complete_bytes += 4 + 8 + 8 + 4 + 4 + static_cast<int64_t>(e->channel.size()) + e->datalen;
    if (!fn(v)) {
      s.stopped = true;
      break;
    }
  }
  return s;
}

ReadSummary ForEachEvent(const LogParts& parts, const std::function<bool(const EventView&)>& fn) {
  ReadSummary total;
  for (const std::string& part : parts) {
    const ReadSummary s = ForEachEvent(part, fn);
    total.events += s.events;
    total.file_bytes += s.file_bytes;
    total.complete_bytes += s.complete_bytes;
    if (s.stopped) {
      total.stopped = true;
      break;
    }
  }
  return total;
}

}  // namespace tp::log
