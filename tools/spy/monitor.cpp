#include "tools/spy/monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/value.hpp"

namespace tp::spy {

namespace lr = tp::lcmreflect;

namespace {
constexpr std::pair<const char*, SortKey> kSortNames[] = {
    {"channel", SortKey::kChannel}, {"type", SortKey::kType},     {"rate", SortKey::kRate},
    {"jitter", SortKey::kJitter},   {"bw", SortKey::kBandwidth},  {"lost", SortKey::kLost},
    {"age", SortKey::kAge},         {"count", SortKey::kCount}};

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Pad(std::string s, size_t width, bool right) {
  if (s.size() > width) s = s.substr(0, width - 1) + "~";
  const std::string fill(width - s.size(), ' ');
  return right ? fill + s : s + fill;
}
}  // namespace

std::optional<SortKey> ParseSortKey(std::string_view name) {
  for (const auto& [n, k] : kSortNames)
    if (name == n) return k;
  return std::nullopt;
}

const char* SortKeyName(SortKey key) {
  for (const auto& [n, k] : kSortNames)
    if (k == key) return n;
  return "?";
}

void SortRows(std::vector<ChannelRow>* rows, SortKey key, bool reverse) {
  auto number = [key](const ChannelRow& r) -> double {
    switch (key) {
      case SortKey::kRate: return r.rate_hz;
      case SortKey::kJitter: return r.jitter_s;
      case SortKey::kBandwidth: return r.bandwidth_Bps;
      case SortKey::kLost: return static_cast<double>(r.lost);
      case SortKey::kAge: return r.age_s;
      case SortKey::kCount: return static_cast<double>(r.count);
      default: return 0;
    }
  };
  // a before b in the normal order: names A-Z, numbers largest first; ties by channel.
  auto before = [&](const ChannelRow& a, const ChannelRow& b) {
    if (key == SortKey::kChannel) return a.channel < b.channel;
    if (key == SortKey::kType) return a.type != b.type ? a.type < b.type : a.channel < b.channel;
    const double x = number(a), y = number(b);
    return x != y ? x > y : a.channel < b.channel;
  };
  std::sort(rows->begin(), rows->end(), [&](const ChannelRow& a, const ChannelRow& b) {
    return reverse ? before(b, a) : before(a, b);
  });
}

TrafficMonitor::TrafficMonitor(const lr::TypeRegistry& types, double window_s)
    : types_(&types), window_s_(window_s) {}

size_t TrafficMonitor::FirstInWindow(const Channel& c, double now_s) const {
  // The newest sample before the window stays as an anchor for channels slower than the window.
  size_t k = 0;
  while (k + 1 < c.samples.size() && c.samples[k + 1].t_s <= now_s - window_s_) ++k;
  return k;
}

void TrafficMonitor::Add(std::string_view channel, const void* data, size_t size, double t_s) {
  auto it = channels_.find(channel);
  if (it == channels_.end()) it = channels_.emplace(std::string(channel), Channel{}).first;
  Channel& c = it->second;
  ++c.count;
  c.samples.push_back({t_s, static_cast<int64_t>(size)});
  c.samples.erase(c.samples.begin(), c.samples.begin() + FirstInWindow(c, t_s));
  const auto* bytes = static_cast<const uint8_t*>(data);
  c.latest.bytes.assign(bytes, bytes + size);
  c.latest.receive_time_s = t_s;

  c.stream.Add(*types_, data, size);
}

std::vector<ChannelRow> TrafficMonitor::Snapshot(double now_s) const {
  std::vector<ChannelRow> rows;
  for (const auto& [name, c] : channels_) {
    ChannelRow r;
    r.channel = name;
    r.fingerprint = c.stream.fingerprint();
    r.known = c.stream.type() != nullptr;
    r.type = r.known ? c.stream.type()->full_name : "unknown";
    r.count = c.count;
    r.lost = c.stream.lost();
    r.publishers = static_cast<int64_t>(c.stream.publishers());
    r.reordered = c.stream.reordered();
    r.errors = c.stream.errors();
    r.age_s = now_s - c.latest.receive_time_s;
    r.size_bytes = static_cast<int64_t>(c.latest.bytes.size());
    const size_t first = FirstInWindow(c, now_s);
    const size_t n = c.samples.size() - first;
    if (n >= 2 && c.samples.back().t_s > now_s - window_s_) {
      const double t0 = c.samples[first].t_s, t1 = c.samples.back().t_s;
      const double mean = (t1 - t0) / static_cast<double>(n - 1);
      const double end = std::max(t1, now_s - mean);
      if (end > t0) {
        int64_t bytes = 0;
        double sum = 0, sum2 = 0, max = 0;
        for (size_t k = first + 1; k < c.samples.size(); ++k) {
          bytes += c.samples[k].size;
          const double p = c.samples[k].t_s - c.samples[k - 1].t_s;
          sum += p;
          sum2 += p * p;
          max = std::max(max, p);
        }
        const double m = static_cast<double>(n - 1);
        r.rate_hz = m / (end - t0);
        r.bandwidth_Bps = static_cast<double>(bytes) / (end - t0);
        r.period_mean_s = sum / m;
        r.jitter_s = n >= 3 ? std::sqrt(std::max(0.0, sum2 / m - r.period_mean_s * r.period_mean_s)) : 0;
        r.period_max_s = max;
      }
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

const TrafficMonitor::Latest* TrafficMonitor::LatestOf(const std::string& channel) const {
  auto it = channels_.find(channel);
  return it == channels_.end() ? nullptr : &it->second.latest;
}

std::vector<std::string> TableLines(const std::vector<ChannelRow>& rows_in,
                                    const TableOptions& options) {
  std::vector<ChannelRow> rows = rows_in;
  SortRows(&rows, options.sort, options.reverse);
  size_t cw = 7, tw = 4;
  for (const auto& r : rows) {
    cw = std::max(cw, r.channel.size());
    tw = std::max(tw, r.known ? r.type.size() : std::string("unknown 0x0123456789abcdef").size());
  }
  cw = std::min<size_t>(cw, 40);
  tw = std::min<size_t>(tw, 32);
  auto mark = [&](SortKey k, const char* title) {
    std::string t = title;
    if (k == options.sort) t += options.reverse ? " ^" : " v";
    return t;
  };
  std::vector<std::string> lines;
  lines.push_back(Pad(mark(SortKey::kChannel, "CHANNEL"), cw, false) + "  " +
                  Pad(mark(SortKey::kType, "TYPE"), tw, false) + "  " +
                  Pad(mark(SortKey::kRate, "RATE Hz"), 9, true) + "  " +
                  Pad(mark(SortKey::kJitter, "JITTER ms"), 10, true) + "  " +
                  Pad(mark(SortKey::kBandwidth, "BW kB/s"), 9, true) + "  " +
                  Pad(mark(SortKey::kLost, "LOST"), 7, true) + "  " +
                  Pad(mark(SortKey::kAge, "AGE s"), 7, true) + "  " +
                  Pad(mark(SortKey::kCount, "MSGS"), 9, true) + "  " + Pad("ERR", 5, true));
  for (const auto& r : rows) {
    const std::string type = r.known ? r.type : "unknown " + lr::FingerprintHex(r.fingerprint);
    const std::string age = r.age_s < 100 ? Format("%.2f", r.age_s) : Format("%.0f", r.age_s);
    std::string line = Pad(r.channel, cw, false) + "  " + Pad(type, tw, false) + "  " +
                       Pad(Format("%.1f", r.rate_hz), 9, true) + "  " +
                       Pad(Format("%.3f", r.jitter_s * 1e3), 10, true) + "  " +
                       Pad(Format("%.1f", r.bandwidth_Bps / 1e3), 9, true) + "  " +
                       Pad(std::to_string(r.lost), 7, true) + "  " + Pad(age, 7, true) + "  " +
                       Pad(std::to_string(r.count), 9, true) + "  " +
                       Pad(std::to_string(r.errors), 5, true);
    lines.push_back(std::move(line));
  }
  if (options.width > 0)
    for (auto& l : lines)
      if (static_cast<int>(l.size()) > options.width) l.resize(options.width);
  return lines;
}

std::string SnapshotJson(const std::vector<ChannelRow>& rows, const std::string& lcm_url,
                         double window_s, double elapsed_s) {
  std::ostringstream o;
  o << "{\"lcm_url\":" << lr::JsonQuote(lcm_url) << ",\"window_s\":" << lr::JsonNumber(window_s)
    << ",\"elapsed_s\":" << lr::JsonNumber(elapsed_s) << ",\"channels\":[";
  for (size_t k = 0; k < rows.size(); ++k) {
    const ChannelRow& r = rows[k];
    o << (k ? "," : "") << "{\"channel\":" << lr::JsonQuote(r.channel)
      << ",\"type\":" << lr::JsonQuote(r.type)
      << ",\"fingerprint\":" << lr::JsonQuote(lr::FingerprintHex(r.fingerprint))
      << ",\"known\":" << (r.known ? "true" : "false") << ",\"count\":" << r.count
      << ",\"rate_hz\":" << lr::JsonNumber(r.rate_hz)
      << ",\"period_mean_s\":" << lr::JsonNumber(r.period_mean_s)
      << ",\"jitter_s\":" << lr::JsonNumber(r.jitter_s)
      << ",\"period_max_s\":" << lr::JsonNumber(r.period_max_s)
      << ",\"bandwidth_Bps\":" << lr::JsonNumber(r.bandwidth_Bps) << ",\"lost\":" << r.lost << ",\"publishers\":" << r.publishers
      << ",\"reordered\":" << r.reordered << ",\"errors\":" << r.errors
      << ",\"age_s\":" << lr::JsonNumber(r.age_s) << ",\"size_bytes\":" << r.size_bytes << "}";
  }
  o << "]}";
  return o.str();
}

std::vector<std::string> DecodeLines(const TrafficMonitor& monitor, const lr::TypeRegistry& types,
                                     const std::string& channel, double now_s) {
  const auto* latest = monitor.LatestOf(channel);
  if (!latest) return {channel + ": no message yet"};
  const lr::Decoded d = lr::Decode(types, latest->bytes.data(), latest->bytes.size());
  std::vector<std::string> lines;
  const std::string type = d.type ? d.type->full_name : "unknown";
  lines.push_back(channel + "  " + type + "  " + lr::FingerprintHex(d.fingerprint) + "  " +
                  std::to_string(latest->bytes.size()) + " bytes  age " +
                  Format("%.3f", now_s - latest->receive_time_s) + " s");
  if (!d.ok()) {
    lines.push_back("  cannot decode: " + d.error);
    return lines;
  }
  std::istringstream text(lr::ToText(d.value, 2));
  for (std::string l; std::getline(text, l);) lines.push_back(l);
  return lines;
}

std::string DecodeJson(const TrafficMonitor& monitor, const lr::TypeRegistry& types,
                       const std::string& channel, double now_s) {
  const auto* latest = monitor.LatestOf(channel);
  std::ostringstream o;
  o << "{\"channel\":" << lr::JsonQuote(channel);
  if (!latest) {
    o << ",\"error\":\"no message\"}";
    return o.str();
  }
  const lr::Decoded d = lr::Decode(types, latest->bytes.data(), latest->bytes.size());
  o << ",\"type\":" << lr::JsonQuote(d.type ? d.type->full_name : "unknown")
    << ",\"fingerprint\":" << lr::JsonQuote(lr::FingerprintHex(d.fingerprint))
    << ",\"size_bytes\":" << latest->bytes.size()
    << ",\"age_s\":" << lr::JsonNumber(now_s - latest->receive_time_s);
  if (d.ok())
    o << ",\"value\":" << lr::ToJson(d.value);
  else
    o << ",\"error\":" << lr::JsonQuote(d.error);
  o << "}";
  return o.str();
}

}  // namespace tp::spy
