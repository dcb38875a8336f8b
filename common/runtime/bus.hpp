#pragma once
// The message bus: a small interface over LCM with a real (udpm) and an in-memory implementation.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace tp {

// Raw message handler: channel, encoded bytes, receive time (monotonic seconds, see MonotonicSeconds()).
using RawHandler = std::function<void(const std::string& channel, const void* data, int size,
                                      double receive_time_s)>;

class Bus {
 public:
  virtual ~Bus() = default;
  // Publishes encoded bytes on a channel. Returns false when the transport refused the message.
  virtual bool Publish(const std::string& channel, const void* data, int size) = 0;
  // Subscribes to channels matching a POSIX extended regex (LCM semantics: whole-name match).
  // Returns an id for Unsubscribe. Handlers run on the thread that calls Handle().
  virtual int Subscribe(const std::string& channel_regex, RawHandler handler) = 0;
  // Once Unsubscribe returns, the handler is not running on any other thread and never runs
  // again: it waits for a dispatch in progress, so whatever the handler captured may be
  // destroyed right after. (A handler must not unsubscribe itself.)
  virtual void Unsubscribe(int id) = 0;
  // Dispatches pending messages, waiting at most timeout_ms for the first one (the LCM bus at
  // most 64 per lane per call: call again for the rest).
  // Returns the number of messages dispatched (0 on timeout), -1 on a transport error.
  virtual int Handle(int timeout_ms) = 0;
  // The URL this bus talks on ("memory://" for the in-memory bus).
  virtual std::string url() const = 0;
};

// The default LCM URL: $TP_LCM_URL if set, else udpm://239.255.76.67:7667?ttl=0.
std::string DefaultLcmUrl();

// Opens a real LCM bus on `url`. The URL is LCM's with one option of ours: `lanes=1`
// (udpm://ADDRESS:PORT?ttl=0&lanes=1) carries each channel of LaneChannels() on a multicast port
// of its own (PORT + 1000 * (i + 1)) and the rest on PORT, so a process only receives the
// high-rate streams it subscribes to. Every process of a stack must agree on it; upstream lcm-spy
// and lcm-logger on PORT then see only the channels that are not on lanes (tp-spy and tp-log see
// all). A lane is received without LCM's receive thread: the bus reads the lane's multicast
// socket itself, on the thread that calls Handle(), and parses LCM's datagrams (short and
// fragmented; publishing goes through LCM). Throws std::invalid_argument naming the URL when the
// option is malformed. When self_test is true, checks that a message published on the
// bus comes back (multicast loopback works) and throws std::runtime_error with one line that names
// the URL and the commands that fix it when it does not.
std::unique_ptr<Bus> MakeLcmBus(const std::string& url, bool self_test = true);

// The channels that travel on lanes of their own with lanes=1, in port order.
const std::vector<std::string>& LaneChannels();

// For a lanes=1 URL, each lane's channel and the plain LCM URL of its port, in port order (what an
// upstream LCM client opens to hear that channel); empty without lanes. Throws like MakeLcmBus.
std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url);

// In-memory bus for tests: Publish() queues, Handle() delivers queued messages in order to every
// matching subscriber. Thread-safe. Several MemoryBus handles may share one Medium to emulate
// several processes on one network.
class MemoryBus final : public Bus {
 public:
  struct Medium;
  MemoryBus();
  explicit MemoryBus(std::shared_ptr<Medium> medium);
  ~MemoryBus() override;
  bool Publish(const std::string& channel, const void* data, int size) override;
  int Subscribe(const std::string& channel_regex, RawHandler handler) override;
  void Unsubscribe(int id) override;
  int Handle(int timeout_ms) override;
  std::string url() const override { return "memory://"; }
  std::shared_ptr<Medium> medium() const { return medium_; }
  // Delivers everything queued (repeatedly, until the queue is empty). Returns messages delivered.
  int HandleAll();

 private:
  std::shared_ptr<Medium> medium_;
  int endpoint_;
  std::recursive_mutex dispatch_mutex_;  // held while this endpoint's handlers run
};

// Runs bus.Handle() on its own thread until destroyed or Stop() is called. With rt_priority > 0
// the thread asks for SCHED_FIFO at that priority: a real-time control loop whose inputs arrive
// through a normal-priority thread waits for that thread under load (what --rt-priority gives the
// loop, the bus thread needs too).
class BusThread {
 public:
  explicit BusThread(Bus& bus, int rt_priority = 0);
  ~BusThread();
  BusThread(const BusThread&) = delete;
  BusThread& operator=(const BusThread&) = delete;
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tp
