// Upstream LCM tools on the demo's URL beside the whole loopback stack (tp-launch): lcm-logger
// records every channel the stack publishes (each process' socket filter keeps only what it
// subscribed to, but every channel is on the one port), and lcm-logplayer's replay of that log
// reaches a process of ours through its filter. Port 7773.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "common/runtime/channels.hpp"
#include "common/runtime/clock.hpp"
#include "common/runtime/estop.hpp"
#include "common/runtime/messages.hpp"
#include "common/testing/process.hpp"
#include "tools/log/log_io.hpp"
#include "tp/haptic_sensor_t.hpp"
#include "tp/remote_state_t.hpp"

namespace tp {
namespace {

namespace fs = std::filesystem;
using testutil::Child;
using testutil::ReadFile;
using testutil::WaitFor;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// The upstream tools themselves, not the venv's Python wrappers (a wrapper passes no SIGINT on).
std::string Upstream(const std::string& tool) { return std::string(TP_LCM_BIN) + "/" + tool; }

// What tools/demo.sh runs on, on a port of this test's own.
const std::string kUrl = "udpm://239.255.76.67:7773?ttl=0";

// Every channel of `log` (read with the project's LCM log reader) and its count.
std::map<std::string, int64_t> ChannelCounts(const std::string& log) {
  std::map<std::string, int64_t> counts;
  log::ForEachEvent(log, [&](const log::EventView& e) {
    ++counts[*e.channel];
    return true;
  });
  return counts;
}

// The channels the stack must publish at least (the lanes of old, which upstream tools did not
// see, and the rest of the contract), so that the test cannot pass on a stack that said nothing.
std::set<std::string> ExpectedChannels() {
  std::set<std::string> out(channels::Lanes().begin(), channels::Lanes().end());
  for (const char* c : {channels::kHeartbeat, channels::kPlatformTarget, channels::kTrackingOperator,
                        channels::kTrackingPlatform, channels::kTrackingBodies, channels::kRemoteBaseCommand,
                        channels::kEstop}) {
    out.insert(c);
  }
  return out;
}

class UpstreamToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Env("TP_ROOT").empty()) GTEST_SKIP() << "TP_ROOT not set (run through ctest or tools/tp test)";
    setenv("TP_LCM_URL", kUrl.c_str(), 1);
    dir_ = fs::temp_directory_path() / ("tp_upstream_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    Stop(stack_, 20.0);
    Stop(logger_, 10.0);
    if (!HasFailure()) fs::remove_all(dir_);
  }
  static void Stop(std::unique_ptr<Child>& child, double timeout_s) {
    if (!child) return;
    child->Signal(SIGINT);
    if (!child->Wait(timeout_s)) child->Signal(SIGKILL);
    child->Wait(5.0);
    child.reset();
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
  std::unique_ptr<Child> logger_, stack_;
};

TEST_F(UpstreamToolsTest, LcmLoggerRecordsEveryChannelOfTheStackAndLogplayerReachesOurProcesses) {
  // What the stack publishes, as one of our processes with a pattern (no filter) hears it.
  auto bus = MakeLcmBus(kUrl);
  std::mutex mutex;
  std::set<std::string> heard;
  bus->Subscribe(".*", [&](const std::string& c, const void*, int, double) {
    std::lock_guard<std::mutex> lock(mutex);
    heard.insert(c);
  });
  auto thread = std::make_unique<BusThread>(*bus);
  const std::string log = Path("upstream.lcm");
  logger_ = std::make_unique<Child>(std::vector<std::string>{Upstream("lcm-logger"), "-l", kUrl, "--flush-interval=100", log},
                                    Path("logger.out"), Path("logger.err"));
  // The logger records before the stack starts: a probe of ours reached its file.
  const uint8_t probe[1] = {1};
  ASSERT_TRUE(WaitFor(
      [&] {
        bus->Publish("TP_TEST_PROBE", probe, sizeof(probe));
        return fs::exists(log) && ChannelCounts(log).count("TP_TEST_PROBE") > 0;
      },
      20.0))
      << ReadFile(Path("logger.err"));
  stack_ = std::make_unique<Child>(
      std::vector<std::string>{"tp-launch", Env("TP_ROOT") + "/config/stacks/loopback.yaml", "--var",
                               "SCENARIO=" + Env("TP_ROOT") + "/config/scenarios/paper_path.yaml"},
      Path("stack.log"), Path("stack.err"));
  const std::set<std::string> expected = ExpectedChannels();
  std::set<std::string> seen;  // what had been heard when every expected channel had
  ASSERT_TRUE(WaitFor(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        seen = heard;
        for (const auto& c : expected) {
          if (!seen.count(c)) return false;
        }
        return true;
      },
      90.0))
      << "the stack did not publish every channel; log in " << Path("stack.log") << "\n"
      << ReadFile(Path("stack.log")).substr(0, 4000);
  // Every channel heard that the stack keeps publishing (not the one-shot self-tests of each
  // process' start) reaches the logger's file, and 300 sensor samples for the replay; the file is
  // read about once a second (it grows fast).
  std::set<std::string> periodic;
  for (const auto& c : seen) {
    if (c.rfind("TP_SELFTEST_", 0) != 0 && c != "LCM_SELF_TEST") periodic.insert(c);
  }
  std::map<std::string, int64_t> counts;
  double next_read = 0;
  const auto all_logged = [&] {
    if (MonotonicSeconds() < next_read) return false;
    next_read = MonotonicSeconds() + 1.0;
    counts = ChannelCounts(log);
    for (const auto& c : periodic) {
      if (!counts.count(c)) return false;
    }
    // and enough of the haptic loop to replay below
    const auto sensors = counts.find(channels::HapticSensor("LEFT"));
    const auto remotes = counts.find(channels::kRemoteState);
    return sensors != counts.end() && sensors->second >= 300 && remotes != counts.end() && remotes->second >= 30;
  };
  const bool logged = WaitFor(all_logged, 60.0);
  Stop(logger_, 10.0);
  Stop(stack_, 20.0);
  thread.reset();
  for (const auto& c : periodic) {
    EXPECT_GT(counts.count(c) ? counts.at(c) : 0, 0) << "lcm-logger did not record " << c;
  }
  EXPECT_TRUE(logged);
  counts = ChannelCounts(log);
  std::printf("[ measured ] lcm-logger recorded %zu channels, our pattern subscriber heard %zu periodic ones\n",
              counts.size(), periodic.size());
  for (const auto& [c, n] : counts) std::printf("[ measured ]   %s %lld\n", c.c_str(), static_cast<long long>(n));
  ASSERT_GE(counts.count(channels::HapticSensor("LEFT")) ? counts.at(channels::HapticSensor("LEFT")) : 0, 300);

  // The replay reaches a process of ours that subscribes by name (its socket filter admits the
  // channel) and its messages decode and pass validation.
  auto replay_bus = MakeLcmBus(kUrl);
  Subscriber<haptic_sensor_t> sensor(*replay_bus, channels::HapticSensor("LEFT"));
  Subscriber<remote_state_t> remote(*replay_bus, channels::kRemoteState);
  BusThread replay_thread(*replay_bus);
  Child player({Upstream("lcm-logplayer"), "-l", kUrl, log}, Path("player.out"), Path("player.err"));
  EXPECT_TRUE(WaitFor([&] { return sensor.counters().accepted >= 100 && remote.counters().accepted >= 10; }, 60.0))
      << "replayed " << sensor.counters().accepted << " sensor and " << remote.counters().accepted
      << " remote states; player: " << ReadFile(Path("player.err"));
  EXPECT_EQ(sensor.counters().rejected, 0);
  EXPECT_EQ(remote.counters().rejected, 0);
  player.Signal(SIGINT);
  player.Wait(10.0);
}

}  // namespace
}  // namespace tp
