#include "tools/log/export.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <memory>
#include <stdexcept>
#include <unordered_map>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/value.hpp"

namespace tp::log {

namespace lr = tp::lcmreflect;
namespace fs = std::filesystem;

namespace {

// Column order of one channel: the union of every message's flat paths, each new path placed right
// after the path that precedes it in the message where it first appears.
class Columns {
 public:
  void Merge(const std::vector<std::string>& paths) {
    auto cursor = order_.begin();
    for (const auto& p : paths) {
      auto it = where_.find(p);
      if (it == where_.end()) {
        auto ins = order_.insert(cursor, p);
        where_.emplace(p, ins);
        cursor = std::next(ins);
      } else {
        cursor = std::next(it->second);
      }
    }
  }
  std::vector<std::string> List() const { return {order_.begin(), order_.end()}; }

 private:
  std::list<std::string> order_;
  std::unordered_map<std::string, std::list<std::string>::iterator> where_;
};

struct Channel {
  Columns columns;
  bool utime_first = false;   // the type's first member is a scalar utime
  bool exported = false;
  ExportedFile file;
  std::vector<std::string> header;
  std::unordered_map<std::string, size_t> index;
  std::unique_ptr<std::ofstream> out;
};

std::vector<std::string> Paths(const lr::Value& v) {
  std::vector<std::string> paths;
  lr::Flatten(v, [&](const std::string& p, const lr::Value&) { paths.push_back(p); });
  return paths;
}

}  // namespace

std::string ChannelFileName(const std::string& channel) {
  std::string s = channel.empty() ? "_" : channel;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) c = '_';
  if (s == "." || s == "..") s = "_";
  return s;
}

namespace {

using ChannelMap = std::map<std::string, Channel>;

// Pass 1: every matching channel's columns; a warning per channel of an unknown type.
ChannelMap CollectColumns(const LogParts& log, const lr::TypeRegistry& types, ChannelFilter& filter,
                          std::vector<std::string>* warnings) {
  ChannelMap channels;
  std::map<std::string, std::string> unknown;  // channel -> fingerprint
  ForEachEvent(log, [&](const EventView& e) {
    if (!filter.Matches(*e.channel)) return true;
    const lr::Decoded d = lr::Decode(types, e.data, static_cast<size_t>(e.size));
    Channel& c = channels[*e.channel];
    if (!d.ok()) {
      if (d.status == lr::DecodeStatus::kUnknownType && !c.exported)
        unknown.emplace(*e.channel, lr::FingerprintHex(d.fingerprint));
      return true;
    }
    if (!c.exported) {
      c.exported = true;
      unknown.erase(*e.channel);
      c.utime_first = !d.type->members.empty() && d.type->members[0].name == "utime" &&
                      d.type->members[0].dims.empty();
    }
    c.columns.Merge(Paths(d.value));
    return true;
  });
  for (const auto& [ch, fp] : unknown)
    warnings->push_back(ch + ": unknown type (fingerprint " + fp + "), not exported");
  return channels;
}

// One CSV file per exported channel in out_dir (a unique name for each), with its header row.
void OpenFiles(ChannelMap& channels, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create (" + ec.message() + ")");
  std::map<std::string, std::string> taken;  // file name -> channel
  for (auto& [name, c] : channels) {
    if (!c.exported) continue;
    std::string file = ChannelFileName(name);
    for (int k = 2; taken.count(file); ++k) file = ChannelFileName(name) + "-" + std::to_string(k);
    taken[file] = name;
    c.file.channel = name;
    c.file.path = (fs::path(out_dir) / (file + ".csv")).string();
    if (!c.utime_first) c.header.push_back("utime");
    for (auto& col : c.columns.List()) c.header.push_back(col);
    c.header.push_back("log_utime");
    for (size_t k = 0; k < c.header.size(); ++k) c.index.emplace(c.header[k], k);
    c.out = std::make_unique<std::ofstream>(c.file.path, std::ios::trunc);
    for (size_t k = 0; k < c.header.size(); ++k)
      *c.out << (k ? "," : "") << lr::CsvCell(c.header[k]);
    *c.out << "\n";
    if (!*c.out) throw std::runtime_error(c.file.path + ": cannot write");
  }
}

// Pass 2: one row per decodable message of an exported channel (the others counted as skipped).
void WriteRows(const LogParts& log, const lr::TypeRegistry& types, ChannelMap& channels) {
  std::vector<std::string> row;
  ForEachEvent(log, [&](const EventView& e) {
    auto it = channels.find(*e.channel);
    if (it == channels.end() || !it->second.exported) return true;
    Channel& c = it->second;
    const lr::Decoded d = lr::Decode(types, e.data, static_cast<size_t>(e.size));
    if (!d.ok()) {
      ++c.file.skipped;
      return true;
    }
    row.assign(c.header.size(), "");
    const std::string stamp = std::to_string(e.timestamp);
    if (!c.utime_first) row[0] = stamp;
    row.back() = stamp;
    lr::Flatten(d.value, [&](const std::string& p, const lr::Value& v) {
      row[c.index.at(p)] = lr::CsvCell(lr::FormatLeaf(v, "1", "0"));
    });
    for (size_t k = 0; k < row.size(); ++k) *c.out << (k ? "," : "") << row[k];
    *c.out << "\n";
    ++c.file.rows;
    return true;
  });
}

}  // namespace

ExportResult ExportCsv(const LogParts& log, const lr::TypeRegistry& types,
                       ChannelFilter& filter, const std::string& out_dir) {
  ExportResult result;
  ChannelMap channels = CollectColumns(log, types, filter, &result.warnings);
  OpenFiles(channels, out_dir);
  WriteRows(log, types, channels);
  for (auto& [name, c] : channels) {
    if (!c.exported) continue;
    c.out->flush();
    if (!*c.out) throw std::runtime_error(c.file.path + ": write failed");
    if (c.file.skipped)
      result.warnings.push_back(name + ": " + std::to_string(c.file.skipped) +
                                " message(s) did not decode, left out");
    result.files.push_back(c.file);
  }
  return result;
}

}  // namespace tp::log
