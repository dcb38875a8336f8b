// The node lifecycle against its rules (lifecycle.hpp): every transition from every state,
// accepted or refused; a fault latched until a reset; nothing runs after an e-stop or a hold
// without an enable; the heartbeat state of each lifecycle state (lcmtypes/heartbeat_t.lcm).
#include "common/runtime/lifecycle.hpp"

#include <array>
#include <string>

#include <gtest/gtest.h>

#include "tp/heartbeat_t.hpp"

namespace tp {
namespace {

using S = NodeState;
using T = Transition;

constexpr std::array<T, 9> kAll{T::kConfigure, T::kActivate, T::kDeactivate, T::kSafeStop, T::kHold,
                                T::kEnable,    T::kEstop,    T::kFault,      T::kReset};
const std::string kWhy = "why";
const std::string kNext = "next";

// A lifecycle brought into `state` by the shortest ordinary path (each step asserted).
Lifecycle In(S state) {
  Lifecycle life;
  auto step = [&](T t) { EXPECT_TRUE(life.Apply(t, kWhy)) << ToString(t); };
  if (state == S::kUnconfigured) return life;
  step(T::kConfigure);
  switch (state) {
    case S::kActive: step(T::kActivate); break;
    case S::kSafeStop: step(T::kSafeStop); break;
    case S::kHold: step(T::kHold); break;
    case S::kEstopped: step(T::kEstop); break;
    case S::kFault: step(T::kFault); break;
    default: break;
  }
  EXPECT_EQ(life.state(), state);
  return life;
}

struct Expected {
  S from;
  T transition;
  bool accepted;
  S to;  // when accepted
};

// The transition table written from the rules, independent of the implementation: a running
// state (inactive, active, safe stop) may activate, deactivate, stop, hold, e-stop or fault; a
// hold and an e-stop leave only by an enable (the e-stop through a hold or a safe stop first);
// a fault only by a reset; an unconfigured node only configures.
const Expected kTable[] = {
    {S::kUnconfigured, T::kConfigure, true, S::kInactive},
    {S::kUnconfigured, T::kActivate, false, {}},
    {S::kUnconfigured, T::kDeactivate, false, {}},
    {S::kUnconfigured, T::kSafeStop, false, {}},
    {S::kUnconfigured, T::kHold, false, {}},
    {S::kUnconfigured, T::kEnable, false, {}},
    {S::kUnconfigured, T::kEstop, false, {}},
    {S::kUnconfigured, T::kFault, false, {}},
    {S::kUnconfigured, T::kReset, false, {}},

    {S::kInactive, T::kConfigure, false, {}},
    {S::kInactive, T::kActivate, true, S::kActive},
    {S::kInactive, T::kDeactivate, true, S::kInactive},
    {S::kInactive, T::kSafeStop, true, S::kSafeStop},
    {S::kInactive, T::kHold, true, S::kHold},
    {S::kInactive, T::kEnable, false, {}},
    {S::kInactive, T::kEstop, true, S::kEstopped},
    {S::kInactive, T::kFault, true, S::kFault},
    {S::kInactive, T::kReset, false, {}},

    {S::kActive, T::kConfigure, false, {}},
    {S::kActive, T::kActivate, true, S::kActive},
    {S::kActive, T::kDeactivate, true, S::kInactive},
    {S::kActive, T::kSafeStop, true, S::kSafeStop},
    {S::kActive, T::kHold, true, S::kHold},
    {S::kActive, T::kEnable, false, {}},
    {S::kActive, T::kEstop, true, S::kEstopped},
    {S::kActive, T::kFault, true, S::kFault},
    {S::kActive, T::kReset, false, {}},

    {S::kSafeStop, T::kConfigure, false, {}},
    {S::kSafeStop, T::kActivate, true, S::kActive},
    {S::kSafeStop, T::kDeactivate, true, S::kInactive},
    {S::kSafeStop, T::kSafeStop, true, S::kSafeStop},
    {S::kSafeStop, T::kHold, true, S::kHold},
    {S::kSafeStop, T::kEnable, false, {}},  // nothing to enable
    {S::kSafeStop, T::kEstop, true, S::kEstopped},
    {S::kSafeStop, T::kFault, true, S::kFault},
    {S::kSafeStop, T::kReset, false, {}},

    {S::kHold, T::kConfigure, false, {}},
    {S::kHold, T::kActivate, false, {}},
    {S::kHold, T::kDeactivate, false, {}},
    {S::kHold, T::kSafeStop, true, S::kSafeStop},
    {S::kHold, T::kHold, true, S::kHold},
    {S::kHold, T::kEnable, true, S::kInactive},
    {S::kHold, T::kEstop, true, S::kEstopped},
    {S::kHold, T::kFault, true, S::kFault},
    {S::kHold, T::kReset, false, {}},

    {S::kEstopped, T::kConfigure, false, {}},
    {S::kEstopped, T::kActivate, false, {}},
    {S::kEstopped, T::kDeactivate, false, {}},
    {S::kEstopped, T::kSafeStop, true, S::kSafeStop},
    {S::kEstopped, T::kHold, true, S::kHold},
    {S::kEstopped, T::kEnable, false, {}},
    {S::kEstopped, T::kEstop, true, S::kEstopped},
    {S::kEstopped, T::kFault, true, S::kFault},
    {S::kEstopped, T::kReset, false, {}},

    {S::kFault, T::kConfigure, false, {}},
    {S::kFault, T::kActivate, false, {}},
    {S::kFault, T::kDeactivate, false, {}},
    {S::kFault, T::kSafeStop, false, {}},
    {S::kFault, T::kHold, false, {}},
    {S::kFault, T::kEnable, false, {}},
    {S::kFault, T::kEstop, true, S::kEstopped},
    {S::kFault, T::kFault, true, S::kFault},
    {S::kFault, T::kReset, true, S::kInactive},
};

TEST(Lifecycle, TakesEveryAllowedTransitionAndRefusesEveryOther) {
  int checked = 0;
  for (const Expected& e : kTable) {
    Lifecycle life = In(e.from);
    const std::string& reason_before = life.reason();
    const bool accepted = life.Apply(e.transition, kNext);
    const std::string what = std::string(ToString(e.from)) + " --" + ToString(e.transition) + "-->";
    EXPECT_EQ(accepted, e.accepted) << what;
    if (e.accepted) {
      EXPECT_EQ(life.state(), e.to) << what;
      EXPECT_EQ(&life.reason(), &kNext) << what << ": the reason of the latest transition";
      EXPECT_EQ(life.last_transition(), e.transition) << what;
    } else {
      EXPECT_EQ(life.state(), e.from) << what << ": a refused transition changes nothing";
      EXPECT_EQ(&life.reason(), &reason_before) << what;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 7 * static_cast<int>(kAll.size())) << "every (state, transition) pair";
}

TEST(Lifecycle, StartsUnconfiguredWithNoReason) {
  Lifecycle life;
  EXPECT_EQ(life.state(), S::kUnconfigured);
  EXPECT_EQ(life.reason(), "");
  EXPECT_FALSE(life.enable_pending());
  EXPECT_FALSE(life.fault_latched());
}

TEST(Lifecycle, MapsEachStateToItsHeartbeatState) {
  EXPECT_EQ(HeartbeatState(S::kUnconfigured), +heartbeat_t::STARTING);
  EXPECT_EQ(HeartbeatState(S::kInactive), +heartbeat_t::STARTING);
  EXPECT_EQ(HeartbeatState(S::kActive), +heartbeat_t::RUNNING);
  EXPECT_EQ(HeartbeatState(S::kSafeStop), +heartbeat_t::SAFE_STOP);
  EXPECT_EQ(HeartbeatState(S::kHold), +heartbeat_t::HOLD);
  EXPECT_EQ(HeartbeatState(S::kEstopped), +heartbeat_t::ESTOPPED);
  EXPECT_EQ(HeartbeatState(S::kFault), +heartbeat_t::FAULT);
  for (const Expected& e : kTable) {
    const Lifecycle life = In(e.from);
    EXPECT_EQ(life.heartbeat_state(), HeartbeatState(e.from)) << ToString(e.from);
  }
}

TEST(Lifecycle, KeepsAFaultLatchedUntilAReset) {
  Lifecycle life = In(S::kActive);
  ASSERT_TRUE(life.Fault(kWhy));
  for (T t : {T::kActivate, T::kDeactivate, T::kSafeStop, T::kHold, T::kEnable, T::kConfigure}) {
    EXPECT_FALSE(life.Apply(t, kNext)) << ToString(t);
    EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::FAULT) << ToString(t);
  }
  EXPECT_TRUE(life.Reset(kNext));
  EXPECT_EQ(life.state(), S::kInactive);
  EXPECT_FALSE(life.fault_latched());
  EXPECT_FALSE(life.Reset(kNext)) << "nothing left to reset";
  EXPECT_TRUE(life.Activate(kNext)) << "a fault that was never part of an e-stop needs no enable";
}

TEST(Lifecycle, ShowsAnEstopOverALatchedFaultAndKeepsTheFault) {
  Lifecycle life = In(S::kFault);
  ASSERT_TRUE(life.Estop(kWhy));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::ESTOPPED);
  EXPECT_TRUE(life.fault_latched());
  EXPECT_FALSE(life.Hold(kNext)) << "a release does not clear the fault";
  EXPECT_FALSE(life.SafeStop(kNext));
  EXPECT_TRUE(life.Fault(kNext));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::FAULT);
  ASSERT_TRUE(life.Reset(kNext));
  EXPECT_FALSE(life.Activate(kNext)) << "the reset clears the fault, not the e-stop's enable";
  ASSERT_TRUE(life.Hold(kNext));
  ASSERT_TRUE(life.Enable(kNext));
  EXPECT_TRUE(life.Activate(kNext));
}

TEST(Lifecycle, ResetOfAFaultUnderAnEstopLeavesTheEstop) {
  Lifecycle life = In(S::kFault);
  ASSERT_TRUE(life.Estop(kWhy));
  ASSERT_TRUE(life.Reset(kNext));
  EXPECT_EQ(life.state(), S::kEstopped);
  EXPECT_FALSE(life.fault_latched());
}

TEST(Lifecycle, NeverRunsAfterAnEstopWithoutAnEnable) {
  Lifecycle life = In(S::kActive);
  ASSERT_TRUE(life.Estop(kWhy));
  EXPECT_FALSE(life.Enable(kNext)) << "an enable while the e-stop latches";
  // Whatever else the node asks, it does not run.
  for (T t : {T::kSafeStop, T::kActivate, T::kDeactivate, T::kHold, T::kActivate, T::kSafeStop, T::kActivate}) {
    life.Apply(t, kNext);
    EXPECT_NE(life.state(), S::kActive) << ToString(t);
    EXPECT_NE(life.state(), S::kInactive) << ToString(t);
  }
  EXPECT_TRUE(life.enable_pending());
  ASSERT_TRUE(life.Enable(kNext)) << "an enable from a safe stop";
  EXPECT_EQ(life.state(), S::kSafeStop) << "enabled, its own cause still stops it";
  EXPECT_TRUE(life.Activate(kNext));
}

TEST(Lifecycle, NeverRunsAfterAHoldWithoutAnEnable) {
  Lifecycle life = In(S::kActive);
  ASSERT_TRUE(life.Hold(kWhy));
  EXPECT_FALSE(life.Activate(kNext));
  EXPECT_FALSE(life.Deactivate(kNext));
  ASSERT_TRUE(life.SafeStop(kNext));
  EXPECT_FALSE(life.Activate(kNext)) << "a safe stop on top of a hold keeps the enable pending";
  ASSERT_TRUE(life.Hold(kNext));
  ASSERT_TRUE(life.Enable(kNext));
  EXPECT_EQ(life.state(), S::kInactive);
  EXPECT_FALSE(life.enable_pending());
  EXPECT_FALSE(life.Enable(kNext)) << "one enable per hold";
  EXPECT_TRUE(life.Activate(kNext));
}

TEST(Lifecycle, AFaultDuringAHoldKeepsTheEnablePending) {
  Lifecycle life = In(S::kHold);
  ASSERT_TRUE(life.Fault(kWhy));
  ASSERT_TRUE(life.Reset(kNext));
  EXPECT_FALSE(life.Activate(kNext));
  EXPECT_TRUE(life.enable_pending());
}

TEST(Lifecycle, ResumesFromASafeStopWhenAsked) {
  Lifecycle life = In(S::kActive);
  ASSERT_TRUE(life.SafeStop(kWhy));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::SAFE_STOP);
  EXPECT_TRUE(life.Activate(kNext));
  EXPECT_EQ(life.heartbeat_state(), +heartbeat_t::RUNNING);
}

TEST(Lifecycle, AProcessThatNeverMovesRunsAgainOnceNothingStopsIt) {
  Lifecycle estopped = In(S::kEstopped);
  RunWithoutMotion(/*ready=*/true, kNext, &estopped);
  EXPECT_EQ(estopped.state(), S::kActive) << "after an e-stop's release";
  Lifecycle faulty = In(S::kFault);
  ASSERT_TRUE(faulty.Estop(kWhy));
  RunWithoutMotion(/*ready=*/false, kNext, &faulty);
  EXPECT_EQ(faulty.state(), S::kInactive) << "the fault reset, the release enabled, still waiting";
  EXPECT_FALSE(faulty.fault_latched());
  EXPECT_FALSE(faulty.enable_pending());
  RunWithoutMotion(/*ready=*/true, kNext, &faulty);
  EXPECT_EQ(faulty.heartbeat_state(), +heartbeat_t::RUNNING);
}

TEST(Lifecycle, FollowsTheEstopOfAProcessThatMoves) {
  Lifecycle life = In(S::kActive);
  FollowEstop(/*latched=*/true, /*enabled=*/false, kWhy, &life);
  EXPECT_EQ(life.state(), S::kEstopped);
  FollowEstop(/*latched=*/false, /*enabled=*/false, kWhy, &life);
  EXPECT_EQ(life.state(), S::kHold) << "released: holding until an enable";
  EXPECT_FALSE(life.Activate(kNext));
  FollowEstop(/*latched=*/false, /*enabled=*/true, kWhy, &life);
  EXPECT_EQ(life.state(), S::kInactive) << "enabled: the node's own causes decide";
  EXPECT_TRUE(life.Activate(kNext));
  Lifecycle at_once = In(S::kEstopped);
  FollowEstop(/*latched=*/false, /*enabled=*/true, kWhy, &at_once);
  EXPECT_EQ(at_once.state(), S::kInactive) << "a release and an enable in one cycle";
  Lifecycle faulty = In(S::kFault);
  FollowEstop(/*latched=*/false, /*enabled=*/true, kWhy, &faulty);
  EXPECT_EQ(faulty.state(), S::kFault) << "an enable does not clear a fault";
}

}  // namespace
}  // namespace tp
