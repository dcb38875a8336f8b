#pragma once
// The LCM transport: a bus on one LCM URL (LcmBus), the self-test that multicast works, and the
// pieces the laned bus (lanes.hpp) is built from. Knows no channel of the application.
#include <map>
#include <mutex>
#include <regex>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "common/runtime/bus.hpp"

namespace tp {

// A bus that can be polled with others (what the laned bus, lanes.hpp, is made of): the
// descriptor to poll and a bounded drain. Handle() alone is the poll of that descriptor followed
// by a drain.
class BusPart : public Bus {
 public:
  int Handle(int timeout_ms) override;
  // The descriptor that becomes readable when a message is waiting (call it only on a part that
  // has a subscription).
  virtual int Fileno() = 0;
  // Dispatches what is already waiting without blocking, a bounded batch. Returns the count, -1
  // on an error.
  virtual int Drain() = 0;
};

// The plain LCM bus: every channel on the URL's one port, LCM's own receive thread, any URL LCM
// supports. Throws std::runtime_error with LcmFixHint() when LCM cannot open the URL.
class LcmBus final : public BusPart {
 public:
  explicit LcmBus(const std::string& url);
  ~LcmBus() override;
  bool Publish(const std::string& channel, const void* data, int size) override;
  int Subscribe(const std::string& regex, RawHandler handler) override;
  // Waits for a dispatch in progress on the bus thread: once this returns, the handler is not
  // running and never runs again (the handler's captures may be destroyed right after).
  void Unsubscribe(int id) override;
  // The descriptor that becomes readable when a message is queued (sets up LCM's receive side:
  // call it only on a bus that subscribes).
  int Fileno() override;
  // Dispatches what is already queued without blocking, at most kMaxDrain messages (a control
  // loop that dispatches its own bus between cycles is then held up by at most that many under a
  // flood; a bus thread just calls again). Returns the count, -1 on an error.
  static constexpr int kMaxDrain = 64;
  int Drain() override;
  std::string url() const override { return url_; }

 private:
  struct Entry {
    RawHandler handler;
    lcm::Subscription* subscription = nullptr;
  };
  std::string url_;
  lcm::LCM lcm_;
  std::mutex mutex_;
  // Held while handlers run (recursive: a handler may subscribe or unsubscribe others).
  std::recursive_mutex dispatch_mutex_;
  std::map<int, Entry> subs_;
  int next_id_ = 1;
};

// `what` followed by the commands that make multicast usable on this host.
std::string LcmFixHint(const std::string& what);

// Checks that a message published on `bus` comes back within 1 s (multicast loopback works);
// throws std::runtime_error with one line naming the URL and the fix when it does not.
void LcmSelfTest(Bus& bus);

// A channel name rather than a pattern (letters, digits, _ - /).
bool IsLiteralChannel(const std::string& regex);

// `regex` compiled as a POSIX extended regular expression (LCM's channel patterns). Throws
// std::invalid_argument naming the pattern and `url` when it is malformed.
std::regex CompileChannelPattern(const std::string& regex, const std::string& url);

}  // namespace tp
