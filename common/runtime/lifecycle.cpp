#include "common/runtime/lifecycle.hpp"

#include "tp/heartbeat_t.hpp"

namespace tp {

const std::string Lifecycle::kNoReason;

int8_t HeartbeatState(NodeState state) {
  switch (state) {
    case NodeState::kUnconfigured:
    case NodeState::kInactive: return heartbeat_t::STARTING;
    case NodeState::kActive: return heartbeat_t::RUNNING;
    case NodeState::kSafeStop: return heartbeat_t::SAFE_STOP;
    case NodeState::kHold: return heartbeat_t::HOLD;
    case NodeState::kEstopped: return heartbeat_t::ESTOPPED;
    case NodeState::kFault: return heartbeat_t::FAULT;
  }
  return heartbeat_t::FAULT;
}

const char* ToString(NodeState state) {
  switch (state) {
    case NodeState::kUnconfigured: return "unconfigured";
    case NodeState::kInactive: return "inactive";
    case NodeState::kActive: return "active";
    case NodeState::kSafeStop: return "safe-stop";
    case NodeState::kHold: return "hold";
    case NodeState::kEstopped: return "estopped";
    case NodeState::kFault: return "fault";
  }
  return "?";
}

const char* ToString(Transition transition) {
  switch (transition) {
    case Transition::kConfigure: return "configure";
    case Transition::kActivate: return "activate";
    case Transition::kDeactivate: return "deactivate";
    case Transition::kSafeStop: return "safe-stop";
    case Transition::kHold: return "hold";
    case Transition::kEnable: return "enable";
    case Transition::kEstop: return "estop";
    case Transition::kFault: return "fault";
    case Transition::kReset: return "reset";
  }
  return "?";
}

bool Lifecycle::Apply(Transition t, const std::string& reason) {
  using S = NodeState;
  const S s = state_;
  if (s == S::kUnconfigured && t != Transition::kConfigure) return false;
  const bool running = s == S::kInactive || s == S::kActive || s == S::kSafeStop;
  S next = s;
  switch (t) {
    case Transition::kConfigure:
      if (s != S::kUnconfigured) return false;
      next = S::kInactive;
      break;
    case Transition::kActivate:
    case Transition::kDeactivate:
      if (!running || enable_pending_ || fault_latched_) return false;
      next = t == Transition::kActivate ? S::kActive : S::kInactive;
      break;
    case Transition::kSafeStop:
      if (fault_latched_ || s == S::kFault) return false;
      next = S::kSafeStop;
      break;
    case Transition::kHold:
      if (fault_latched_ || s == S::kFault) return false;
      next = S::kHold;
      enable_pending_ = true;
      break;
    case Transition::kEnable:
      if (!enable_pending_ || fault_latched_ || (s != S::kHold && s != S::kSafeStop)) return false;
      enable_pending_ = false;
      if (s == S::kHold) next = S::kInactive;
      break;
    case Transition::kEstop:
      next = S::kEstopped;
      enable_pending_ = true;
      break;
    case Transition::kFault:
      next = S::kFault;
      fault_latched_ = true;
      break;
    case Transition::kReset:
      if (!fault_latched_) return false;
      fault_latched_ = false;
      if (s == S::kFault) next = S::kInactive;
      break;
  }
  state_ = next;
  last_ = t;
  reason_ = &reason;
  return true;
}

void FollowEstop(bool latched, bool enabled, const std::string& reason, Lifecycle* life) {
  if (latched) {
    life->Estop(reason);
  } else if (!enabled) {
    life->Hold(reason);
  } else {
    if (life->state() == NodeState::kEstopped) life->Hold(reason);
    life->Enable(reason);
  }
}

void RunWithoutMotion(bool ready, const std::string& reason, Lifecycle* life) {
  life->Reset(reason);
  if (life->enable_pending()) {
    life->Hold(reason);
    life->Enable(reason);
  }
  if (ready) {
    life->Activate(reason);
  } else {
    life->Deactivate(reason);
  }
}

}  // namespace tp
