#pragma once
// Every project message type (lcmtypes/*.lcm) filled with realistic contents: values in their
// physical ranges, strings and nested arrays at the sizes a running stack publishes (three tracked
// bodies, six remote scene objects). Shared by the codec and the messaging benchmarks.
#include <cstdint>
#include <string>

#include "tp/can_frame_t.hpp"
#include "tp/estop_t.hpp"
#include "tp/haptic_command_t.hpp"
#include "tp/haptic_sensor_t.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/platform_state_t.hpp"
#include "tp/platform_target_t.hpp"
#include "tp/remote_arm_command_t.hpp"
#include "tp/remote_base_command_t.hpp"
#include "tp/remote_state_t.hpp"
#include "tp/tracking_bodies_t.hpp"
#include "tp/tracking_operator_t.hpp"
#include "tp/tracking_platform_t.hpp"
#include "tp/wrench_t.hpp"

namespace tp::bench {

inline constexpr int kTrackedBodies = 3;   // torso, head, platform
inline constexpr int kRemoteObjects = 6;   // objects of the default remote scene

// Fill functions: overwrite every field (utime and seq included) with values derived from `seed`.
void FillRealistic(can_frame_t* m, uint64_t seed = 1);
void FillRealistic(estop_t* m, uint64_t seed = 1);
void FillRealistic(haptic_command_t* m, uint64_t seed = 1);
void FillRealistic(haptic_sensor_t* m, uint64_t seed = 1);
void FillRealistic(haptic_state_t* m, uint64_t seed = 1);
void FillRealistic(heartbeat_t* m, uint64_t seed = 1);
void FillRealistic(platform_state_t* m, uint64_t seed = 1);
void FillRealistic(platform_target_t* m, uint64_t seed = 1);
void FillRealistic(remote_arm_command_t* m, uint64_t seed = 1);
void FillRealistic(remote_base_command_t* m, uint64_t seed = 1);
void FillRealistic(remote_state_t* m, uint64_t seed = 1);
void FillRealistic(tracking_bodies_t* m, uint64_t seed = 1);
void FillRealistic(tracking_operator_t* m, uint64_t seed = 1);
void FillRealistic(tracking_platform_t* m, uint64_t seed = 1);
void FillRealistic(wrench_t* m, uint64_t seed = 1);

template <class Msg>
Msg Realistic(uint64_t seed = 1) {
  Msg m{};
  FillRealistic(&m, seed);
  return m;
}

// Calls f(Msg{}) once for every top-level message type (the nested remote_object_t and
// tracking_body_t are covered through remote_state_t and tracking_bodies_t).
template <class F>
void ForEachMessageType(F&& f) {
  f(can_frame_t{});
  f(estop_t{});
  f(haptic_command_t{});
  f(haptic_sensor_t{});
  f(haptic_state_t{});
  f(heartbeat_t{});
  f(platform_state_t{});
  f(platform_target_t{});
  f(remote_arm_command_t{});
  f(remote_base_command_t{});
  f(remote_state_t{});
  f(tracking_bodies_t{});
  f(tracking_operator_t{});
  f(tracking_platform_t{});
  f(wrench_t{});
}

// "haptic_state_t" for tp::haptic_state_t (the .lcm name without the package).
template <class Msg>
std::string MessageName() {
  const std::string full = Msg::getTypeName();
  const auto dot = full.rfind('.');
  return dot == std::string::npos ? full : full.substr(dot + 1);
}

}  // namespace tp::bench
