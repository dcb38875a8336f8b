#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/log/export.hpp"
#include "tools/log/info.hpp"
#include "tools/log/log_io.hpp"
#include "tools/log/recorder.hpp"
#include "tools/log/replay.hpp"
#include "tools/log/session.hpp"
#include "tp/estop_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::log {
namespace {

namespace fs = std::filesystem;

const lcmreflect::TypeRegistry& Reg() { return lcmreflect::TypeRegistry::Builtin(); }

template <class Msg>
std::vector<uint8_t> Bytes(const Msg& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::vector<uint8_t> Wrench(int64_t seq) {
  tp::wrench_t w{};
  w.utime = 1000 + seq;
  w.seq = seq;
  w.force[0] = 0.5 * static_cast<double>(seq);
  w.valid = seq % 2 == 0;
  return Bytes(w);
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("log_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// RFC 4180 cells of one CSV line.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        cells.back() += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

struct Ev {
  std::string channel;
  int64_t t;
  std::vector<uint8_t> data;
};

std::vector<Ev> ReadAll(const LogParts& parts, ReadSummary* summary = nullptr) {
  std::vector<Ev> out;
  const ReadSummary s = ForEachEvent(parts, [&](const EventView& e) {
    out.push_back({*e.channel, e.timestamp, std::vector<uint8_t>(e.data, e.data + e.size)});
    return true;
  });
  if (summary) *summary = s;
  return out;
}
std::vector<Ev> ReadAll(const std::string& path, ReadSummary* summary = nullptr) {
  return ReadAll(LogParts{path}, summary);
}

void ExpectSameEvents(const std::vector<Ev>& back, const std::vector<Ev>& written) {
  ASSERT_EQ(back.size(), written.size());
  for (size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].channel, written[k].channel);
    EXPECT_EQ(back[k].t, written[k].t);
    EXPECT_EQ(back[k].data, written[k].data);
  }
}

// Split by size: every part is a complete LCM log within the size (read on its own by LCM's
// reader), a session folder resolves to all of them in order, and they read back as the one
// stream that was written; an event larger than the size gets a part of its own.
TEST(Recorder, SplitsTheLogIntoCompletePartsWithinTheSize) {
  TempDir dir;
  const int64_t split = 4096;
  std::vector<Ev> written;
  std::vector<std::string> parts;
  {
    Recorder r(dir / "log.lcm", split);
    for (int k = 0; k < 200; ++k) {
      Ev e{"WRENCH", 1'700'000'000'000'000 + 1000 * k, Wrench(k)};
      if (k == 100) e = Ev{"BIG", e.t, std::vector<uint8_t>(3 * split, 0x5a)};
      ASSERT_TRUE(r.Write(e.channel, e.data.data(), static_cast<int>(e.data.size()), e.t));
      written.push_back(e);
    }
    parts = r.parts();
  }
  ASSERT_GT(parts.size(), 3u);
  EXPECT_EQ(parts[1], dir / "log.001.lcm");
  size_t events = 0;
  for (const std::string& part : parts) {
    const auto in_part = ReadAll(part);
    ASSERT_FALSE(in_part.empty()) << part;
    events += in_part.size();
    const bool big = in_part.size() == 1 && in_part[0].channel == "BIG";
    if (!big) EXPECT_LE(static_cast<int64_t>(std::filesystem::file_size(part)), split) << part;
  }
  EXPECT_EQ(events, written.size());
  const SessionPaths paths = ResolveSession(dir.str());
  EXPECT_EQ(paths.logs, parts);
  ReadSummary s;
  ExpectSameEvents(ReadAll(paths.logs, &s), written);
  EXPECT_EQ(s.trailing_bytes(), 0);
  EXPECT_EQ(ResolveSession(dir / "log.lcm").logs, LogParts{dir / "log.lcm"}) << "a file is that file alone";
}

TEST(Recorder, LogReadsBackEveryEventInOrderWithItsTime) {
  TempDir dir;
  std::vector<Ev> written;
  {
    Recorder r(dir / "log.lcm");
    for (int k = 0; k < 50; ++k) {
      Ev e{k % 3 ? "WRENCH" : "OTHER", 1'700'000'000'000'000 + 1000 * k, Wrench(k)};
      ASSERT_TRUE(r.Write(e.channel, e.data.data(), static_cast<int>(e.data.size()), e.t));
      written.push_back(e);
    }
    EXPECT_EQ(r.events(), 50);
    EXPECT_EQ(r.per_channel().at("OTHER"), 17);
  }
  ReadSummary s;
  ExpectSameEvents(ReadAll(dir / "log.lcm", &s), written);
  EXPECT_EQ(s.trailing_bytes(), 0);
  EXPECT_EQ(s.complete_bytes, s.file_bytes);
}

TEST(Recorder, EventsAreInTheFileBeforeTheRecorderIsClosed) {
  TempDir dir;
  Recorder r(dir / "log.lcm");
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(r.Write("W", Wrench(k).data(), static_cast<int>(Wrench(k).size()), k));
  // Still open: another reader already sees all five (what survives a SIGKILL of the recorder).
  EXPECT_EQ(ReadAll(dir / "log.lcm").size(), 5u);
}

// Whatever byte a recorder dies at, the log reads cleanly up to the last complete event.
TEST(LogReader, EveryCutPointReadsUpToTheLastCompleteEvent) {
  TempDir dir;
  std::vector<int64_t> ends;  // file offset after each event
  {
    Recorder r(dir / "full.lcm");
    for (int k = 0; k < 6; ++k) {
      ASSERT_TRUE(r.Write("CHANNEL_" + std::to_string(k), Wrench(k).data(),
                          static_cast<int>(Wrench(k).size()), 100 * k));
      ends.push_back(static_cast<int64_t>(fs::file_size(dir / "full.lcm")));
    }
  }
  const std::string full = Read(dir / "full.lcm");
  for (size_t cut = 0; cut <= full.size(); ++cut) {
    std::ofstream(dir / "cut.lcm", std::ios::binary | std::ios::trunc).write(full.data(), cut);
    ReadSummary s;
    const auto evs = ReadAll(dir / "cut.lcm", &s);
    const size_t complete = std::upper_bound(ends.begin(), ends.end(), static_cast<int64_t>(cut)) - ends.begin();
    ASSERT_EQ(evs.size(), complete) << "cut at " << cut;
    for (size_t k = 0; k < evs.size(); ++k) ASSERT_EQ(evs[k].data, Wrench(static_cast<int>(k)));
    ASSERT_EQ(s.trailing_bytes(), static_cast<int64_t>(cut) - (complete ? ends[complete - 1] : 0))
        << "cut at " << cut << " file " << s.file_bytes << " complete " << s.complete_bytes;
  }
}

TEST(Session, ResolvesFoldersAndLogFiles) {
  TempDir dir;
  fs::create_directories(dir / "s1");
  { Recorder r(dir / "s1/log.lcm"); }
  EXPECT_EQ(ResolveSession(dir / "s1").log, dir / "s1/log.lcm");
  EXPECT_EQ(ResolveSession(dir / "s1").manifest, dir / "s1/manifest.yaml");
  EXPECT_EQ(ResolveSession(dir / "s1/log.lcm").dir, dir / "s1");
  fs::create_directories(dir / "s2");
  { Recorder r(dir / "s2/other.lcm"); }
  EXPECT_EQ(ResolveSession(dir / "s2").log, dir / "s2/other.lcm");  // an lcm-logger file
  { Recorder r(dir / "s2/third.lcm"); }
  EXPECT_THROW(ResolveSession(dir / "s2"), std::runtime_error);
  EXPECT_THROW(ResolveSession(dir / "nope"), std::runtime_error);
}

TEST(Session, FoldersAreNamedAndNeverReused) {
  TempDir dir;
  const int64_t t = 1'700'000'000'000'000;
  const std::string a = CreateSessionFolder(dir.str(), "", t);
  const std::string b = CreateSessionFolder(dir.str(), "", t);
  EXPECT_NE(a, b);
  EXPECT_EQ(fs::path(b).filename().string(), fs::path(a).filename().string() + "-2");
  EXPECT_EQ(CreateSessionFolder(dir.str(), "run1", t), dir / "run1");
  EXPECT_THROW(CreateSessionFolder(dir.str(), "run1", t), std::runtime_error);
  EXPECT_THROW(CreateSessionFolder(dir.str(), "a/b", t), std::runtime_error);
  EXPECT_THROW(CreateSessionFolder(dir.str(), "..", t), std::runtime_error);
}

TEST(Session, ManifestRoundTripsAndCopiesStackFiles) {
  TempDir dir;
  std::ofstream(dir / "arm.yaml") << "mass_kg: 2\n";
  std::ofstream(dir / "scenario.yaml") << "path: []\n";
  std::ofstream(dir / "base.yaml") << "name: base\nprocesses:\n  - name: a\n    command: [tp-x, --config, \""
                                   << (dir / "arm.yaml") << "\", \"--scenario=" << (dir / "scenario.yaml")
                                   << "\", --side, left, --missing, " << (dir / "nope.yaml") << "]\n";
  std::ofstream(dir / "top.yaml") << "name: top\nextends: base.yaml\n";
  const auto chain = StackChain(dir / "top.yaml");
  ASSERT_EQ(chain.size(), 2u);
  EXPECT_EQ(chain[1], dir / "base.yaml");
  const auto files = StackCommandFiles(dir / "top.yaml");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], dir / "arm.yaml");
  EXPECT_EQ(files[1], dir / "scenario.yaml");

  fs::create_directories(dir / "session");
  Manifest m;
  m.session = "session";
  m.tool_version = "9.9";
  m.host = "h";
  m.user = "u";
  m.lcm_url = "udpm://239.255.76.67:7761?ttl=0";
  m.channels = "HAPTIC_.*|PLATFORM_STATE";
  m.command_line = {"tp-log", "record", "--name", "x y"};
  m.git_revision = "abc";
  m.git_dirty = true;
  m.start_utime = 1'700'000'000'123'456;
  m.end_utime = m.start_utime + 5'000'000;
  m.clean_stop = true;
  m.events = 42;
  m.stack.push_back(CopyIntoSession(dir / "session", "stack", dir / "top.yaml"));
  m.configs.push_back(CopyIntoSession(dir / "session", "config", dir / "arm.yaml"));
  m.configs.push_back(CopyIntoSession(dir / "session", "config", dir / "arm.yaml"));
  EXPECT_EQ(m.configs[1].copy, "config/arm-2.yaml");
  EXPECT_EQ(Read(dir / "session/config/arm.yaml"), "mass_kg: 2\n");
  WriteManifest(dir / "session/manifest.yaml", m);
  const Manifest r = ReadManifest(dir / "session/manifest.yaml");
  EXPECT_EQ(r.channels, m.channels);
  EXPECT_EQ(r.command_line, m.command_line);
  EXPECT_EQ(r.start_utime, m.start_utime);
  EXPECT_EQ(r.end_utime, m.end_utime);
  EXPECT_TRUE(r.clean_stop);
  EXPECT_TRUE(r.git_dirty);
  EXPECT_EQ(r.events, 42);
  ASSERT_EQ(r.configs.size(), 2u);
  EXPECT_EQ(r.configs[0].source, dir / "arm.yaml");
  EXPECT_EQ(r.stack[0].copy, "stack/top.yaml");
  EXPECT_NE(Read(dir / "session/manifest.yaml").find("start_time: "), std::string::npos);
  EXPECT_THROW(ReadManifest(dir / "nope.yaml"), std::runtime_error);
}

TEST(Info, CountsRatesSeqGapsTimeGapsTypesAndErrors) {
  TempDir dir;
  {
    Recorder r(dir / "log.lcm");
    int64_t t = 1'000'000;
    for (int64_t seq = 0; seq < 200; ++seq) {
      t += seq == 150 ? 500'000 : 10'000;  // 0.5 s hole before seq 150
      if (seq % 20 == 7) continue;         // 10 lost
      r.Write("WRENCH", Wrench(seq).data(), static_cast<int>(Wrench(seq).size()), t);
      if (seq % 50 == 0) {
        const uint8_t unknown[] = {9, 9, 9, 9, 9, 9, 9, 9, 1};
        r.Write("ODD", unknown, sizeof(unknown), t);
        auto cut = Wrench(seq);
        r.Write("ODD", cut.data(), static_cast<int>(cut.size()) - 1, t);
      }
    }
  }
  const LogInfo info = ComputeInfo(ResolveSession(dir.str()), Reg());
  ASSERT_EQ(info.channels.size(), 2u);
  const ChannelInfo& odd = info.channels[0];
  const ChannelInfo& w = info.channels[1];
  EXPECT_EQ(w.channel, "WRENCH");
  EXPECT_EQ(w.count, 190);
  EXPECT_EQ(w.lost, 10);
  EXPECT_EQ(w.reordered, 0);
  EXPECT_EQ(w.errors, 0);
  EXPECT_EQ(w.types, std::vector<std::string>{"tp.wrench_t"});
  EXPECT_NEAR(w.max_gap_s, 0.5, 1e-9);
  EXPECT_NEAR(w.max_gap_at_s, 1.49, 1e-9);
  EXPECT_NEAR(w.rate_hz, 189.0 / 2.48, 1e-6);
  EXPECT_EQ(odd.count, 8);
  EXPECT_EQ(odd.errors, 4);
  ASSERT_EQ(odd.types.size(), 2u);
  EXPECT_EQ(odd.types[0], "unknown 0x0909090909090909");
  EXPECT_EQ(odd.types[1], "tp.wrench_t");
  EXPECT_EQ(info.events, 198);
  EXPECT_NEAR(info.duration_s, 2.48, 1e-9);
  EXPECT_FALSE(info.manifest);
  const YAML::Node j = YAML::Load(InfoJson(info));
  EXPECT_EQ(j["channels"][1]["lost"].as<int>(), 10);
  EXPECT_EQ(j["events"].as<int>(), 198);
  EXPECT_NE(InfoText(info).find("WRENCH"), std::string::npos);
}

TEST(Export, CsvHasUnionColumnsDecodedValuesAndLogTime) {
  TempDir dir;
  {
    Recorder r(dir / "log.lcm");
    for (int k = 0; k < 4; ++k) {
      tp::remote_state_t s{};
      s.utime = 5000 + k;
      s.seq = k;
      s.base_x = 0.1 * k;
      s.grasp_left = k == 2;
      s.num_objects = k;  // 0, 1, 2, 3 objects
      s.objects.resize(k);
      for (int o = 0; o < k; ++o) {
        s.objects[o].name = o == 1 ? "a,\"b\"" : "obj";
        s.objects[o].p[2] = 10 * k + o;
      }
      r.Write("REMOTE_STATE", Bytes(s).data(), static_cast<int>(Bytes(s).size()), 77 + k);
      r.Write("WRENCH", Wrench(k).data(), static_cast<int>(Wrench(k).size()), 78 + k);
      const uint8_t unknown[] = {1, 1, 1, 1, 1, 1, 1, 1};
      r.Write("MYSTERY", unknown, 8, 79);
    }
  }
  ChannelFilter filter("REMOTE_.*|MYSTERY");
  const ExportResult res = ExportCsv(LogParts{dir / "log.lcm"}, Reg(), filter, dir / "csv");
  ASSERT_EQ(res.files.size(), 1u);
  EXPECT_EQ(res.files[0].rows, 4);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("MYSTERY: unknown type (fingerprint 0x0101010101010101)"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "csv/WRENCH.csv"));
  std::istringstream csv(Read(dir / "csv/REMOTE_STATE.csv"));
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> cols;
  for (std::stringstream hs(header); std::getline(hs, line, ',');) cols.push_back(line);
  EXPECT_EQ(cols.front(), "utime");
  EXPECT_EQ(cols[1], "seq");
  EXPECT_EQ(cols.back(), "log_utime");
  auto col = [&](const std::string& name) {
    return std::find(cols.begin(), cols.end(), name) - cols.begin();
  };
  // objects[2].* come after objects[1].* and before flags.
  EXPECT_LT(col("objects[1].quat[3]"), col("objects[2].name"));
  EXPECT_LT(col("objects[2].quat[3]"), col("flags"));
  EXPECT_EQ(col("num_objects") + 1, col("objects[0].name"));
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) rows.push_back(SplitCsv(line));
  ASSERT_EQ(rows.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const auto& r = rows[k];
    ASSERT_EQ(r.size(), cols.size());
    EXPECT_EQ(r[col("utime")], std::to_string(5000 + k));
    EXPECT_EQ(r[col("seq")], std::to_string(k));
    EXPECT_EQ(std::stod(r[col("base_x")]), 0.1 * k);
    EXPECT_EQ(r[col("grasp_left")], k == 2 ? "1" : "0");
    EXPECT_EQ(r[col("num_objects")], std::to_string(k));
    EXPECT_EQ(r[col("log_utime")], std::to_string(77 + k));
    for (int o = 0; o < 3; ++o) {
      const std::string obj = "objects[" + std::to_string(o) + "]";
      if (o < k) {
        EXPECT_EQ(r[col(obj + ".name")], o == 1 ? "a,\"b\"" : "obj");
        EXPECT_EQ(r[col(obj + ".p[2]")], std::to_string(10 * k + o));
      } else {
        EXPECT_EQ(r[col(obj + ".name")], "");  // shorter rows leave the cells empty
        EXPECT_EQ(r[col(obj + ".p[2]")], "");
      }
    }
  }
  EXPECT_EQ(ChannelFileName("A/B c"), "A_B_c");
}

TEST(Replay, PlansAndPlaysTheSelectionWithScaledTiming) {
  TempDir dir;
  {
    Recorder r(dir / "log.lcm");
    const int64_t t0 = 1'000'000'000;
    for (int k = 0; k < 100; ++k) {
      r.Write(k % 2 ? "A" : "B", Wrench(k).data(), static_cast<int>(Wrench(k).size()), t0 + 20'000 * k);
      if (k == 50 || k == 51) {  // a station engaged, then released
        tp::estop_t e{};
        e.instance = 1;
        e.source = "operator";
        e.engaged = k == 50;
        r.Write("TP_ESTOP", Bytes(e).data(), static_cast<int>(Bytes(e).size()), t0 + 20'000 * k);
      }
    }
  }
  ReplayOptions o;
  o.channels = "A|TP_ESTOP";
  o.start_s = 0.5;   // from k = 25
  o.end_s = 1.5;     // to k = 75
  o.speed = 4.0;
  const ReplayPlan plan = PlanReplay(LogParts{dir / "log.lcm"}, o);
  EXPECT_EQ(plan.events, 26);  // odd k in 25..75, no TP_ESTOP without --with-estop
  EXPECT_EQ(plan.first_utime, 1'000'000'000 + 20'000 * 25);
  std::vector<double> dues;
  std::vector<std::string> channels;
  ReplayProgress progress;
  int64_t errors = 0;
  const bool done = PlayOnce(
      LogParts{dir / "log.lcm"}, o, plan, 100.0,
      [&](double due) { dues.push_back(due); return true; },
      [&](const EventView& e) { channels.push_back(*e.channel); return true; }, &progress, &errors);
  EXPECT_TRUE(done);
  ASSERT_EQ(dues.size(), 26u);
  for (size_t k = 0; k < dues.size(); ++k) EXPECT_NEAR(dues[k], 100.0 + 0.04 * k / 4.0, 1e-9);
  EXPECT_EQ(progress.events, 26);
  EXPECT_NEAR(progress.played_s, 1.0, 1e-9);
  for (const auto& c : channels) EXPECT_EQ(c, "A");
  o.with_estop = true;
  EXPECT_EQ(PlanReplay(LogParts{dir / "log.lcm"}, o).events, 27) << "the engaged state, never the release";
  // Aborting stops at once.
  int published = 0;
  EXPECT_FALSE(PlayOnce(
      LogParts{dir / "log.lcm"}, o, plan, 0, [&](double) { return published < 3; },
      [&](const EventView&) { ++published; return true; }, &progress, &errors));
  EXPECT_EQ(published, 3);
  o.speed = 0;
  EXPECT_THROW(PlanReplay(LogParts{dir / "log.lcm"}, o), std::runtime_error);
}

TEST(ChannelFilter, MatchesWholeNamesAndRejectsBadRegexes) {
  ChannelFilter f("HAPTIC_.*_STATE|PLATFORM_STATE");
  EXPECT_TRUE(f.Matches("HAPTIC_LEFT_STATE"));
  EXPECT_TRUE(f.Matches("PLATFORM_STATE"));
  EXPECT_FALSE(f.Matches("PLATFORM_STATE2"));
  EXPECT_FALSE(f.Matches("XHAPTIC_LEFT_STATE"));
  EXPECT_THROW(ChannelFilter("(("), std::runtime_error);
}

}  // namespace
}  // namespace tp::log
