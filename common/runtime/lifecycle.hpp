#pragma once
// The lifecycle every process shares (ros2_control's configure -> activate -> deactivate, plus the
// stops of a teleoperation system): the state a node is in, the transitions it may take, the reason
// of the latest one, and the TP_HEARTBEAT state as a function of it (HeartbeatState).
//
//   kUnconfigured --Configure--> kInactive <--Deactivate/Activate--> kActive
//   any configured state but kFault --SafeStop--> kSafeStop  (an input stale or invalid, a
//                                    subsystem holding: stopped; Activate when the cause is gone)
//   any configured state --Estop--> kEstopped     (e-stop latched)
//   kEstopped | kInactive | kActive | kSafeStop --Hold--> kHold  (released, waiting for an enable)
//   kHold | kSafeStop --Enable--> (kHold -> kInactive)            (the explicit enable)
//   any configured state --Fault--> kFault        (latched until Reset)
//   kFault --Reset--> kInactive
//
// Two latches make the safety rules hold whatever a node asks:
//  - enable pending (set by Estop and Hold, cleared only by Enable): Activate and Deactivate are
//    refused, so nothing runs again after an e-stop or a hold without an explicit enable; Enable is
//    refused in kEstopped (the e-stop must no longer latch: Hold or SafeStop first).
//  - fault latched (set by Fault, cleared only by Reset): every transition but Fault, Estop and
//    Reset is refused. An e-stop shows over a latched fault; Reset clears the latch (and leaves
//    kFault for kInactive), it never clears a pending enable.
// Self-transitions (SafeStop while in kSafeStop, ...) are accepted and update the reason: a node
// re-asserts its state every cycle. A refused transition changes nothing and returns false.
// Allocation-free: a reason is kept by pointer, so it must outlive the lifecycle (a member string
// of the node, or a string such as EstopGuard::reason() whose address is stable).
#include <cstdint>
#include <string>

namespace tp {

enum class NodeState : int8_t {
  kUnconfigured,  // constructed, not configured         -> heartbeat STARTING
  kInactive,      // configured, not running (waiting)    -> STARTING
  kActive,        // running                              -> RUNNING
  kSafeStop,      // stopped for a cause that can clear   -> SAFE_STOP
  kHold,          // e-stop released, waiting for enable  -> HOLD
  kEstopped,      // e-stop latched                       -> ESTOPPED
  kFault,         // fault, latched until a reset         -> FAULT
};

enum class Transition : int8_t { kConfigure, kActivate, kDeactivate, kSafeStop, kHold, kEnable, kEstop, kFault, kReset };

// The heartbeat_t state constant of `state` (the mapping above).
int8_t HeartbeatState(NodeState state);
const char* ToString(NodeState state);
const char* ToString(Transition transition);

class Lifecycle {
 public:
  Lifecycle() = default;

  // The transitions; each returns true when accepted (rules in the header comment).
  bool Configure(const std::string& reason) { return Apply(Transition::kConfigure, reason); }
  bool Activate(const std::string& reason) { return Apply(Transition::kActivate, reason); }
  bool Deactivate(const std::string& reason) { return Apply(Transition::kDeactivate, reason); }
  bool SafeStop(const std::string& reason) { return Apply(Transition::kSafeStop, reason); }
  bool Hold(const std::string& reason) { return Apply(Transition::kHold, reason); }
  bool Enable(const std::string& reason) { return Apply(Transition::kEnable, reason); }
  bool Estop(const std::string& reason) { return Apply(Transition::kEstop, reason); }
  bool Fault(const std::string& reason) { return Apply(Transition::kFault, reason); }
  bool Reset(const std::string& reason) { return Apply(Transition::kReset, reason); }
  bool Apply(Transition transition, const std::string& reason);

  NodeState state() const { return state_; }
  int8_t heartbeat_state() const { return HeartbeatState(state_); }
  // The reason given with the latest accepted transition ("" before any).
  const std::string& reason() const { return *reason_; }
  Transition last_transition() const { return last_; }
  bool enable_pending() const { return enable_pending_; }
  bool fault_latched() const { return fault_latched_; }

 private:
  static const std::string kNoReason;
  NodeState state_ = NodeState::kUnconfigured;
  Transition last_ = Transition::kConfigure;
  const std::string* reason_ = &kNoReason;
  bool enable_pending_ = false;
  bool fault_latched_ = false;
};

// The e-stop's part of the lifecycle of a process that moves, first among a cycle's transitions:
// Estop while the e-stop `latched`, Hold while released but not `enabled`, Enable once enabled
// (through a Hold when the release and the enable came in one cycle); each carries `reason`.
// When `enabled` the node's own causes decide the state.
void FollowEstop(bool latched, bool enabled, const std::string& reason, Lifecycle* life);

// For a process that never moves (tracking, the bridge, tools), once neither an e-stop nor a fault
// stops it: it resets a latched fault whose cause is gone, gives itself the enable an e-stop release
// needs (Hold then Enable: there is nothing to move), then activates when `ready`, else deactivates
// (waiting). Each transition carries `reason`.
void RunWithoutMotion(bool ready, const std::string& reason, Lifecycle* life);

}  // namespace tp
