#include "tools/spy/monitor.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "tp/estop_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::spy {
namespace {

const lcmreflect::TypeRegistry& Reg() { return lcmreflect::TypeRegistry::Builtin(); }

template <class Msg>
std::vector<uint8_t> Bytes(const Msg& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::vector<uint8_t> Wrench(int64_t seq) {
  tp::wrench_t w{};
  w.seq = seq;
  w.force[0] = static_cast<double>(seq);
  return Bytes(w);
}

const ChannelRow& Row(const std::vector<ChannelRow>& rows, const std::string& channel) {
  auto it = std::find_if(rows.begin(), rows.end(), [&](const ChannelRow& r) { return r.channel == channel; });
  EXPECT_NE(it, rows.end()) << channel;
  return *it;
}

TEST(TrafficMonitor, PeriodicPublisherGivesExactRateZeroJitterAndBandwidth) {
  TrafficMonitor m(Reg(), 2.0);
  const auto b = Wrench(0);
  double t = 0;
  for (int k = 0; k < 300; ++k) m.Add("W", Wrench(k).data(), b.size(), t = 10.0 + 0.01 * k);
  const auto rows = m.Snapshot(t + 0.004);
  ASSERT_EQ(rows.size(), 1u);
  const ChannelRow& r = rows[0];
  EXPECT_EQ(r.type, "tp.wrench_t");
  EXPECT_TRUE(r.known);
  EXPECT_EQ(r.count, 300);
  EXPECT_NEAR(r.rate_hz, 100.0, 1e-6);
  EXPECT_NEAR(r.period_mean_s, 0.01, 1e-9);
  EXPECT_NEAR(r.jitter_s, 0.0, 1e-7);
  EXPECT_NEAR(r.bandwidth_Bps, 100.0 * b.size(), 1e-3);
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.errors, 0);
  EXPECT_NEAR(r.age_s, 0.004, 1e-9);
  EXPECT_EQ(r.size_bytes, static_cast<int64_t>(b.size()));
}

TEST(TrafficMonitor, JitterIsTheStandardDeviationOfThePeriod) {
  TrafficMonitor m(Reg(), 10.0);
  double t = 0;
  for (int k = 0; k < 101; ++k) {
    m.Add("W", Wrench(k).data(), Wrench(k).size(), t);
    t += (k % 2) ? 0.011 : 0.009;  // periods 9, 11, 9, 11 ... ms
  }
  const ChannelRow r = m.Snapshot(1.0)[0];
  EXPECT_NEAR(r.period_mean_s, 0.010, 1e-9);
  EXPECT_NEAR(r.jitter_s, 0.001, 1e-7);
  EXPECT_NEAR(r.period_max_s, 0.011, 1e-9);
  EXPECT_NEAR(r.rate_hz, 100.0, 1e-6);
}

TEST(TrafficMonitor, SeqGapsAreLostMessagesAndBackwardsSeqIsCounted) {
  TrafficMonitor m(Reg(), 2.0);
  int64_t expected_lost = 0;
  double t = 0;
  for (int64_t seq = 0; seq < 100; ++seq) {
    if (seq % 10 == 3) {
      ++expected_lost;
      continue;
    }
    m.Add("W", Wrench(seq).data(), Wrench(seq).size(), t += 0.01);
  }
  m.Add("W", Wrench(5).data(), Wrench(5).size(), t += 0.01);  // publisher restart
  m.Add("W", Wrench(6).data(), Wrench(6).size(), t += 0.01);
  const ChannelRow r = m.Snapshot(t)[0];
  EXPECT_EQ(r.lost, expected_lost);
  EXPECT_EQ(r.reordered, 1);
  EXPECT_EQ(r.count, 100 - expected_lost + 2);
}

std::vector<uint8_t> Heartbeat(const std::string& process, int64_t seq) {
  tp::heartbeat_t h{};
  h.seq = seq;
  h.process = process;
  return Bytes(h);
}

// The one row after TP_HEARTBEAT messages (process, seq), in order, 1 ms apart.
ChannelRow FeedHeartbeats(const std::vector<std::pair<std::string, int64_t>>& messages) {
  TrafficMonitor m(Reg(), 2.0);
  double t = 0;
  for (const auto& [process, seq] : messages) {
    const auto b = Heartbeat(process, seq);
    m.Add("TP_HEARTBEAT", b.data(), b.size(), t += 0.001);
  }
  return m.Snapshot(t)[0];
}

TEST(TrafficMonitor, PublishersWithTheirOwnSeqOnOneChannelLoseNothing) {
  // Ten processes on TP_HEARTBEAT, each counting from its own start, interleaved.
  std::vector<std::pair<std::string, int64_t>> messages;
  for (int64_t k = 0; k < 50; ++k)
    for (int p = 0; p < 10; ++p) messages.emplace_back("tp-" + std::to_string(p), 1000 * p + k);
  const ChannelRow r = FeedHeartbeats(messages);
  EXPECT_EQ(r.count, 500);
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.reordered, 0);
  EXPECT_EQ(r.publishers, 10);
}

TEST(TrafficMonitor, OneDroppedMessageOfOnePublisherIsOneLost) {
  std::vector<std::pair<std::string, int64_t>> messages;
  for (int64_t k = 0; k < 20; ++k) {
    messages.emplace_back("tp-a", k);
    if (k != 7) messages.emplace_back("tp-b", 100 + k);  // tp-b's seq 107 never arrives
  }
  const ChannelRow r = FeedHeartbeats(messages);
  EXPECT_EQ(r.lost, 1);
  EXPECT_EQ(r.reordered, 0);
  EXPECT_EQ(r.publishers, 2);
}

TEST(TrafficMonitor, EstopSendersAreToldApartByTheirSource) {
  TrafficMonitor m(Reg(), 2.0);
  double t = 0;
  for (int64_t k = 0; k < 5; ++k)
    for (const auto& [source, first_seq] : {std::pair{"tp estop", 0}, std::pair{"tp-bridge-master", 500}}) {
      tp::estop_t e{};
      e.seq = first_seq + k;
      e.source = source;
      const auto b = Bytes(e);
      m.Add("TP_ESTOP", b.data(), b.size(), t += 0.01);
    }
  const ChannelRow r = m.Snapshot(t)[0];
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.publishers, 2);
}

TEST(TrafficMonitor, UnknownTypesShortAndGarbagePayloadsAreShownNotFatal) {
  TrafficMonitor m(Reg(), 2.0);
  const uint8_t unknown[] = {1, 2, 3, 4, 5, 6, 7, 8, 42};
  const uint8_t tiny[] = {1, 2};
  auto truncated = Wrench(1);
  truncated.resize(truncated.size() - 3);
  m.Add("U", unknown, sizeof(unknown), 0.0);
  m.Add("T", tiny, sizeof(tiny), 0.0);
  m.Add("G", truncated.data(), truncated.size(), 0.0);
  m.Add("E", nullptr, 0, 0.0);
  const auto rows = m.Snapshot(0.5);
  EXPECT_EQ(Row(rows, "U").type, "unknown");
  EXPECT_FALSE(Row(rows, "U").known);
  EXPECT_EQ(Row(rows, "U").fingerprint, 0x0102030405060708ull);
  EXPECT_EQ(Row(rows, "T").type, "unknown");
  EXPECT_EQ(Row(rows, "G").type, "tp.wrench_t");
  EXPECT_EQ(Row(rows, "G").errors, 1);
  const auto lines = TableLines(rows, {});
  bool shown = false;
  for (const auto& l : lines) shown |= l.find("unknown 0x0102030405060708") != std::string::npos;
  EXPECT_TRUE(shown);
  const auto decoded = DecodeLines(m, Reg(), "U", 0.5);
  EXPECT_NE(decoded[1].find("unknown fingerprint 0x0102030405060708"), std::string::npos);
  EXPECT_NE(DecodeLines(m, Reg(), "G", 0.5)[1].find("truncated"), std::string::npos);
  EXPECT_EQ(DecodeLines(m, Reg(), "NONE", 0.5)[0], "NONE: no message yet");
}

TEST(TrafficMonitor, RateDecaysWhenAChannelGoesQuietAndEndsAtZero) {
  TrafficMonitor m(Reg(), 2.0);
  double t = 0;
  for (int k = 0; k < 200; ++k) m.Add("W", Wrench(k).data(), Wrench(k).size(), t = 0.01 * k);
  EXPECT_NEAR(m.Snapshot(t + 0.005)[0].rate_hz, 100.0, 1e-6);
  const double half = m.Snapshot(t + 1.0)[0].rate_hz;  // 1 s of silence
  EXPECT_LT(half, 60.0);
  EXPECT_GT(half, 40.0);
  EXPECT_EQ(m.Snapshot(t + 2.5)[0].rate_hz, 0.0);
  EXPECT_EQ(m.Snapshot(t + 2.5)[0].count, 200);
}

TEST(TrafficMonitor, ChannelsSlowerThanTheWindowStillGetARate) {
  TrafficMonitor m(Reg(), 2.0);
  for (int k = 0; k < 5; ++k) m.Add("SLOW", Wrench(k).data(), Wrench(k).size(), 4.0 * k);
  EXPECT_NEAR(m.Snapshot(16.5)[0].rate_hz, 0.25, 1e-9);
}

TEST(TrafficMonitor, SortsByEveryColumnAndReverses) {
  TrafficMonitor m(Reg(), 2.0);
  for (int k = 0; k < 50; ++k) m.Add("B_FAST", Wrench(k).data(), Wrench(k).size(), 0.01 * k);
  for (int k = 0; k < 5; ++k) m.Add("A_SLOW", Wrench(2 * k).data(), Wrench(0).size(), 0.1 * k);
  auto rows = m.Snapshot(0.5);
  SortRows(&rows, SortKey::kChannel, false);
  EXPECT_EQ(rows[0].channel, "A_SLOW");
  SortRows(&rows, SortKey::kRate, false);
  EXPECT_EQ(rows[0].channel, "B_FAST");
  SortRows(&rows, SortKey::kRate, true);
  EXPECT_EQ(rows[0].channel, "A_SLOW");
  SortRows(&rows, SortKey::kLost, false);
  EXPECT_EQ(rows[0].channel, "A_SLOW");
  SortRows(&rows, SortKey::kCount, false);
  EXPECT_EQ(rows[0].channel, "B_FAST");
  SortRows(&rows, SortKey::kAge, false);
  EXPECT_EQ(rows[0].channel, "A_SLOW");  // last message at 0.4 s vs 0.49 s
  for (const char* name : {"channel", "type", "rate", "jitter", "bw", "lost", "age", "count"})
    EXPECT_EQ(SortKeyName(*ParseSortKey(name)), std::string(name));
  EXPECT_FALSE(ParseSortKey("nope"));
  const auto lines = TableLines(rows, {SortKey::kRate, false, 30});
  EXPECT_NE(lines[0].find("CHANNEL"), std::string::npos);
  for (const auto& l : lines) EXPECT_LE(l.size(), 30u);
}

TEST(TrafficMonitor, JsonSnapshotAndDecodedMessageParse) {
  TrafficMonitor m(Reg(), 2.0);
  tp::remote_state_t s{};
  s.seq = 3;
  s.num_objects = 2;
  s.objects.resize(2);
  s.objects[1].name = "box \"big\"";
  s.objects[1].p[2] = 0.75;
  m.Add("REMOTE_STATE", Bytes(s).data(), Bytes(s).size(), 1.0);
  m.Add("REMOTE_STATE", Bytes(s).data(), Bytes(s).size(), 1.1);
  const YAML::Node snap = YAML::Load(SnapshotJson(m.Snapshot(1.2), "udpm://x", 2.0, 1.2));
  EXPECT_EQ(snap["lcm_url"].as<std::string>(), "udpm://x");
  ASSERT_EQ(snap["channels"].size(), 1u);
  EXPECT_EQ(snap["channels"][0]["type"].as<std::string>(), "tp.remote_state_t");
  EXPECT_NEAR(snap["channels"][0]["rate_hz"].as<double>(), 10.0, 1e-6);
  EXPECT_EQ(snap["channels"][0]["reordered"].as<int>(), 1);  // same seq twice
  const YAML::Node dec = YAML::Load(DecodeJson(m, Reg(), "REMOTE_STATE", 1.2));
  EXPECT_EQ(dec["value"]["objects"][1]["name"].as<std::string>(), "box \"big\"");
  EXPECT_EQ(dec["value"]["objects"][1]["p"][2].as<double>(), 0.75);
  const auto lines = DecodeLines(m, Reg(), "REMOTE_STATE", 1.2);
  EXPECT_NE(lines[0].find("tp.remote_state_t"), std::string::npos);
  bool nested = false;
  for (const auto& l : lines) nested |= l.find("objects[1]") != std::string::npos;
  EXPECT_TRUE(nested);
}

}  // namespace
}  // namespace tp::spy
