#pragma once
// The message bus: a small interface over LCM with a real (udpm) and an in-memory implementation.
// Knows no channel of the application.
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

// The LCM buses: lcm_bus.hpp (one URL), lanes.hpp (the lanes=1 option, MakeLcmBus with a lane
// list); channels.hpp opens the application's (MakeLcmBus(url) with channels::Lanes()).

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
