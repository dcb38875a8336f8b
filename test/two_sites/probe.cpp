// two_sites_probe: test program for the two-site tests. `send` publishes numbered messages on
// chosen channels; `recv` counts what arrives on every channel (and keeps the latest heartbeat per
// process and TP_BRIDGE_STATS per bridge) and writes a report when it gets SIGTERM.
//
//   two_sites_probe send --lcm-url U --channels A,B --count N --rate-hz R [--name NAME] [--origin K]
//   two_sites_probe recv --lcm-url U --out FILE --ready FILE
//   two_sites_probe wait-bridge --lcm-url U --name BRIDGE [--timeout S]
//
// Messages on TP_ESTOP are estop_t (released states of station NAME), on TP_HEARTBEAT
// heartbeat_t of process NAME, on every other channel wrench_t with torque[0] = K (the bridge does
// not care about the type). The receiver counts per "CHANNEL@ORIGIN" (origin K, e-stop source,
// heartbeat process or bridge name; no "@" for other types) and rewrites its report every 100 ms
// and at SIGTERM. Report lines: "<kind> <name> <key> <value> ...", kind = channel | heartbeat |
// bridge. wait-bridge exits 0 once BRIDGE reports its link up on TP_BRIDGE_STATS, 1 on timeout.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "common/runtime/cli.hpp"
#include "common/runtime/node.hpp"
#include "tools/bridge/bridge_node.hpp"
#include "tp/wrench_t.hpp"

namespace {

struct ChannelCount {
  int64_t count = 0, first_seq = -1, last_seq = -1, max_seq = -1, gaps = 0, reordered = 0;
  double first_t = 0, last_t = 0;
};

void WriteReport(const std::string& out, const std::map<std::string, ChannelCount>& counts,
                 const std::map<std::string, tp::heartbeat_t>& heartbeats,
                 const std::map<std::string, tp::bridge_stats_t>& bridges);

int64_t SeqOf(const void* data, int size) {
  // LCM encoding: 8-byte type fingerprint, then utime (int64), then seq (int64), big-endian.
  if (size < 24) return -1;
  const auto* p = static_cast<const uint8_t*>(data) + 16;
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}

int Send(const std::string& url, const std::vector<std::string>& channels, int count,
         double rate_hz, const std::string& name, int origin) {
  auto bus = tp::MakeLcmBus(url);
  tp::Publisher<tp::estop_t> estop(*bus, tp::channels::kEstop);
  const int64_t instance = tp::NowUtime();
  tp::Publisher<tp::heartbeat_t> heartbeat(*bus, tp::channels::kHeartbeat);
  std::vector<std::unique_ptr<tp::Publisher<tp::wrench_t>>> others;
  for (const auto& c : channels) others.push_back(std::make_unique<tp::Publisher<tp::wrench_t>>(*bus, c));
  // Relative sleeps on purpose: a late wake-up must not be caught up with a burst, so the
  // spacing of messages on each channel is never below 1/rate_hz.
  const auto pause = std::chrono::duration<double>(1.0 / rate_hz);
  for (int i = 0; i < count && !tp::StopRequested(); ++i) {
    for (size_t k = 0; k < channels.size(); ++k) {
      if (channels[k] == tp::channels::kEstop) {
        tp::estop_t m;
        m.instance = instance;
        m.source = name;
        m.kind = tp::estop_t::STATE;
        m.engaged = false;
        m.reason = "probe " + std::to_string(i);
        estop.Publish(m);
      } else if (channels[k] == tp::channels::kHeartbeat) {
        tp::heartbeat_t m{};
        m.process = name;
        m.state = tp::heartbeat_t::RUNNING;
        heartbeat.Publish(m);
      } else {
        tp::wrench_t m{};
        m.force[0] = i;
        m.torque[0] = origin;
        m.valid = true;
        others[k]->Publish(m);
      }
    }
    std::this_thread::sleep_for(pause);
  }
  return 0;
}

int Recv(const std::string& url, const std::string& out, const std::string& ready) {
  auto bus = tp::MakeLcmBus(url);
  std::mutex mutex;
  std::map<std::string, ChannelCount> counts;
  std::map<std::string, tp::heartbeat_t> heartbeats;
  std::map<std::string, tp::bridge_stats_t> bridges;
  bus->Subscribe(".*", [&](const std::string& channel, const void* d, int n, double t) {
    std::string key = channel;
    int64_t seq = SeqOf(d, n);
    std::lock_guard<std::mutex> lock(mutex);
    tp::heartbeat_t hb{};
    tp::bridge_stats_t bs{};
    tp::estop_t es{};
    tp::wrench_t w{};
    if (hb.decode(d, 0, n) == n) {
      key += "@" + hb.process;
      heartbeats[hb.process] = hb;
    } else if (bs.decode(d, 0, n) == n) {
      key += "@" + bs.process;
      bridges[bs.process] = bs;
    } else if (es.decode(d, 0, n) == n) {
      key += "@" + es.source;
    } else if (w.decode(d, 0, n) == n) {
      key += "@" + std::to_string(static_cast<int>(w.torque[0]));
    }
    ChannelCount& c = counts[key];
    if (c.count == 0) {
      c.first_seq = seq;
      c.first_t = t;
    } else {
      if (seq > c.max_seq + 1) c.gaps += seq - c.max_seq - 1;
      if (seq <= c.last_seq) ++c.reordered;
    }
    ++c.count;
    c.last_seq = seq;
    c.max_seq = std::max(c.max_seq, seq);
    c.last_t = t;
  });
  tp::BusThread thread(*bus);
  std::ofstream(ready) << "ready\n";
  const auto write_report = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    WriteReport(out, counts, heartbeats, bridges);
  };
  for (double next = 0; !tp::StopRequested();) {
    if (tp::MonotonicSeconds() >= next) {
      write_report();
      next = tp::MonotonicSeconds() + 0.1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  thread.Stop();
  write_report();
  return 0;
}

int WaitBridge(const std::string& url, const std::string& name, double timeout_s) {
  auto bus = tp::MakeLcmBus(url);
  std::atomic<bool> up{false};
  bus->Subscribe(tp::bridge::kStatsChannel, [&](const std::string&, const void* d, int n, double) {
    tp::bridge_stats_t m;
    if (m.decode(d, 0, n) == n && m.process == name && m.link_up) up.store(true);
  });
  const double deadline = tp::MonotonicSeconds() + timeout_s;
  while (!up.load() && tp::MonotonicSeconds() < deadline && !tp::StopRequested()) bus->Handle(50);
  if (!up.load()) spdlog::error("{} did not report its link up within {} s", name, timeout_s);
  return up.load() ? 0 : 1;
}

void WriteReport(const std::string& out, const std::map<std::string, ChannelCount>& counts,
                 const std::map<std::string, tp::heartbeat_t>& heartbeats,
                 const std::map<std::string, tp::bridge_stats_t>& bridges) {
  std::ostringstream os;
  for (const auto& [name, c] : counts) {
    os << "channel " << name << " count " << c.count << " first_seq " << c.first_seq << " last_seq "
       << c.last_seq << " max_seq " << c.max_seq << " gaps " << c.gaps << " reordered "
       << c.reordered << " span_s " << c.last_t - c.first_t << "\n";
  }
  for (const auto& [name, h] : heartbeats) {
    os << "heartbeat " << name << " state " << int(h.state) << " rx_messages " << h.rx_messages
       << " rx_rejected " << h.rx_rejected << " rx_lost " << h.rx_lost << " flags " << h.flags
       << "\n";
  }
  for (const auto& [name, b] : bridges) {
    os << "bridge " << name << " link_up " << int(b.link_up) << " tx_datagrams " << b.tx_datagrams
       << " tx_messages " << b.tx_messages << " tx_coalesced " << b.tx_coalesced
       << " tx_emulated_lost " << b.tx_emulated_lost << " echo_suppressed " << b.echo_suppressed
       << " rx_datagrams " << b.rx_datagrams << " rx_messages " << b.rx_messages << " rx_lost "
       << b.rx_lost << " rx_reordered " << b.rx_reordered << " rx_duplicates " << b.rx_duplicates
       << " rx_malformed " << b.rx_malformed << " rx_foreign " << b.rx_foreign
       << " rx_rejected_channel " << b.rx_rejected_channel << " rx_stale " << b.rx_stale
       << " rx_loss_ratio " << b.rx_loss_ratio << " rtt_ms " << b.rtt_ms << " one_way_delay_ms "
       << b.one_way_delay_ms << " secure " << int(b.secure) << " rx_auth_failed " << b.rx_auth_failed
       << " rx_replayed " << b.rx_replayed << " rx_unknown_key " << b.rx_unknown_key
       << " rx_peer_restarts " << b.rx_peer_restarts << " flags " << b.flags << "\n";
  }
  const std::string tmp = out + ".tmp";
  std::ofstream(tmp) << os.str();
  std::filesystem::rename(tmp, out);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Publishes or counts messages for the two-site tests"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  app.require_subcommand(1);
  app.fallthrough();  // --lcm-url and friends may follow the subcommand
  auto* send = app.add_subcommand("send", "publish numbered messages");
  std::string channels, name = "probe";
  int count = 100, origin = 0;
  double timeout_s = 15;
  double rate_hz = 100;
  send->add_option("--channels", channels, "comma-separated channel names")->required();
  send->add_option("--count", count, "messages per channel")->check(CLI::Range(1, 1000000));
  send->add_option("--rate-hz", rate_hz, "messages per second per channel")->check(CLI::Range(0.1, 10000.0));
  send->add_option("--name", name, "process name in heartbeats and e-stop source");
  send->add_option("--origin", origin, "number carried in wrench_t.torque[0]");
  auto* recv = app.add_subcommand("recv", "count messages until SIGTERM, then write a report");
  std::string out, ready;
  recv->add_option("--out", out, "report file")->required();
  recv->add_option("--ready", ready, "file written once subscribed")->required();
  auto* wait = app.add_subcommand("wait-bridge", "wait until a bridge reports its link up");
  wait->add_option("--name", name, "bridge name")->required();
  wait->add_option("--timeout", timeout_s, "seconds")->check(CLI::Range(0.1, 600.0));
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (send->parsed()) {
      std::vector<std::string> list;
      std::stringstream ss(channels);
      for (std::string c; std::getline(ss, c, ',');)
        if (!c.empty()) list.push_back(c);
      return Send(common.lcm_url, list, count, rate_hz, name, origin);
    }
    if (wait->parsed()) return WaitBridge(common.lcm_url, name, timeout_s);
    return Recv(common.lcm_url, out, ready);
  });
}
