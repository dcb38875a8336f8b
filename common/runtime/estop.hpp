#pragma once
// The e-stop as every actuator-side process sees it: a state kept by e-stop stations, not an
// event (lcmtypes/estop_t.lcm, docs/security.md "The e-stop").
#include <functional>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/messages.hpp"
#include "tp/estop_t.hpp"

namespace tp {

namespace channels {
inline constexpr const char* kEstop = "TP_ESTOP";
inline constexpr const char* kFaultReset = "TP_FAULT_RESET";
}  // namespace channels

// Which stations a process obeys. Set by --estop-stations / --estop-timeout-s (cli.hpp).
struct EstopConfig {
  std::vector<std::string> stations{"operator"};  // their releases and enables count; >= 1
  double timeout_s = 0.5;  // a configured station silent for longer than this engages the stop
};

// Throws std::invalid_argument naming the flag when `config` is unusable (no station, an empty
// or overlong name, a timeout outside (0, 10] s).
void ValidateEstopConfig(const EstopConfig& config);

// Counters of the TP_ESTOP input (what was refused and why).
struct EstopCounters {
  int64_t engages = 0;            // ENGAGE events and engaged states taken
  int64_t releases = 0;           // releases that took effect
  int64_t enables = 0;            // enables that took effect
  int64_t refused_releases = 0;   // a new release while a fault persists
  int64_t ignored_releases = 0;   // released states of stations this process is not configured for
  int64_t rejected = 0;           // malformed, or an older instance / a seq that did not advance
};

// Decides whether a process may move. It starts stopped; it is released by a new release of a
// configured station (or the first released state heard after the start), when every configured
// station is present, fresh and released and no fault persists; it then still holds until a new
// enable of a configured station. Engaging is accepted from anyone, at once. Single-threaded:
// call Update() at the start of every cycle, from the loop thread, and read the state after it.
// Update() allocates only when a message arrives (decoding its strings), never per cycle.
class EstopGuard {
 public:
  EstopGuard(Bus& bus, std::string process, EstopConfig config,
             std::function<bool()> fault_active = {});
  // Takes the TP_ESTOP messages that arrived and applies the stations' timeouts at monotonic now_s.
  void Update(double now_s);
  bool latched() const { return latched_; }    // e-stop engaged, or not released since the start
  // An e-stop engaged (by anyone, or by a station's silence), not only the wait at the start: what
  // processes that never move (tracking, the bridge) report.
  bool engaged() const { return latched_ && !start_wait_; }
  bool enabled() const { return enabled_; }    // released and enabled since: the process may move
  bool stopped() const { return !enabled_; }
  // Why the process is stopped; "" when enabled.
  const std::string& reason() const { return reason_; }
  // Engages here at once and tells every process (an ENGAGE event).
  void Trigger(const std::string& reason);
  // Holds until the next enable without engaging the e-stop (e.g. a hardware fault was cleared).
  void RequireEnable(const std::string& reason);
  const EstopCounters& counters() const { return counters_; }
  RxCounters rx() const { return sub_.counters(); }

 private:
  struct Mark {  // a station's count at one moment; instance -1: none known
    int64_t instance = -1;
    int64_t count = 0;
  };
  struct Station {
    std::string name;
    bool heard = false;
    double last_s = 0;  // monotonic receive time of its last accepted state
    int64_t instance = 0, seq = 0, release_count = 0, enable_count = 0;
    bool engaged = true;
    std::string silent_reason, engaged_reason;  // built before they are needed: no allocation per cycle
    Mark release_base, enable_base;  // counts that no longer release / enable
  };
  void Take(const Sample<estop_t>& s);
  void TakeState(Station* st, const estop_t& m, double t);
  void Latch(const std::string& reason);
  void TryRelease(double now_s);
  static bool After(const Station& st, const Mark& base, int64_t count);
  Station* Find(const std::string& name);

  QueueSubscriber<estop_t> sub_;
  Publisher<estop_t> pub_;
  std::string process_;
  EstopConfig config_;
  std::function<bool()> fault_active_;
  std::vector<Station> stations_;
  std::vector<Sample<estop_t>> inbox_;
  int64_t instance_;
  bool latched_ = true;
  bool start_wait_ = true;  // latched since the start, nothing engaged yet
  bool enabled_ = false;
  std::string reason_;
  EstopCounters counters_;
};

// FollowEstop (lifecycle.hpp) with the guard's state. Returns guard.enabled(): then the node's own
// causes decide.
bool FollowEstop(const EstopGuard& guard, const std::string& reason, Lifecycle* life);

}  // namespace tp
