#pragma once
// An e-stop station: the state of one e-stop button, published on TP_ESTOP every period as an
// estop_t STATE (lcmtypes/estop_t.lcm). It starts engaged; it engages on its own command and on
// any ENGAGE event it hears; only its own commands release and enable (control_socket.hpp).
#include <map>
#include <string>
#include <vector>

#include "common/runtime/bus.hpp"
#include "common/runtime/lifecycle.hpp"
#include "common/runtime/messages.hpp"
#include "common/runtime/node.hpp"
#include "tp/estop_t.hpp"
#include "tp/heartbeat_t.hpp"

namespace tp::estop {

struct StationOptions {
  std::string name = "operator";
  double period_s = 0.05;
  bool released_at_start = false;   // the stack's own start: released once, at start
  // The stack's own start: one enable as soon as every one of these processes reports HOLD.
  std::vector<std::string> enable_when_holding;
};

class Station {
 public:
  Station(Bus& bus, StationOptions options);
  // The station's commands. Each returns "ok ..." or "refused: why".
  std::string Engage(const std::string& reason);
  std::string Release();
  std::string Enable();
  std::string Status() const;
  // One control line ("engage [reason]", "release", "enable", "status") -> its reply.
  std::string Command(const std::string& line);
  // Takes ENGAGE events and heartbeats, publishes the state when due. Call every few ms.
  void Update(double now_s);
  // A clean shutdown: the station engages (every process would stop by its silence anyway) and
  // publishes its state and its last heartbeat at once (ESTOPPED "station stopped": a station's
  // lifecycle cannot deactivate while its own e-stop latches).
  void Shutdown(double now_s);
  const estop_t& state() const { return state_; }

 private:
  void StartEnable();

  StationOptions options_;
  QueueSubscriber<estop_t> events_;
  QueueSubscriber<heartbeat_t> heartbeats_;
  Publisher<estop_t> pub_;
  HeartbeatPublisher heartbeat_;
  Lifecycle life_;  // the heartbeat state
  const std::string kReleased;  // its status when released
  estop_t state_{};
  std::map<std::string, int8_t> states_;  // the last heartbeat state of each awaited process
  bool start_enable_pending_;
  double next_publish_s_ = 0;
  double next_wait_log_s_ = 0;
  std::vector<Sample<estop_t>> event_inbox_;
  std::vector<Sample<heartbeat_t>> heartbeat_inbox_;
};

}  // namespace tp::estop
