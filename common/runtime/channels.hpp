#pragma once
// The channel contract of the application (see ARCHITECTURE.md): the channel names, the channels
// that travel on lanes of their own, and the bus every process of a stack opens with them.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/runtime/bus.hpp"

namespace tp {

// Channel names (the contract, see ARCHITECTURE.md).
namespace channels {
inline constexpr const char* kHeartbeat = "TP_HEARTBEAT";
inline constexpr const char* kPlatformState = "PLATFORM_STATE";
inline constexpr const char* kPlatformTarget = "PLATFORM_TARGET";
inline constexpr const char* kTrackingOperator = "TRACKING_OPERATOR";
inline constexpr const char* kTrackingPlatform = "TRACKING_PLATFORM";
inline constexpr const char* kTrackingBodies = "TRACKING_BODIES";
inline constexpr const char* kCanTx = "CAN_PLATFORM_TX";
inline constexpr const char* kCanRx = "CAN_PLATFORM_RX";
inline constexpr const char* kRemoteState = "REMOTE_STATE";
inline constexpr const char* kRemoteBaseCommand = "REMOTE_BASE_COMMAND";
inline constexpr const char* kMasterSimTruth = "MASTER_SIM_TRUTH";  // tp-master-sim's own record
// side: "LEFT" or "RIGHT"
inline std::string HapticSensor(const std::string& side) { return "HAPTIC_" + side + "_SENSOR"; }
inline std::string HapticCommand(const std::string& side) { return "HAPTIC_" + side + "_COMMAND"; }
inline std::string HapticState(const std::string& side) { return "HAPTIC_" + side + "_STATE"; }
inline std::string RemoteWrench(const std::string& side) { return "REMOTE_" + side + "_WRENCH"; }
inline std::string RemoteArmCommand(const std::string& side) {
  return "REMOTE_" + side + "_ARM_COMMAND";
}

// The high-rate point-to-point streams that get a lane of their own with lanes=1 (lanes.hpp), in
// port order: append, never reorder (the order fixes the ports every process of a stack uses).
const std::vector<std::string>& Lanes();
}  // namespace channels

// The bus of a process of the stack: MakeLcmBus (lanes.hpp) with the application's lanes,
// channels::Lanes(). Throws like it.
std::unique_ptr<Bus> MakeLcmBus(const std::string& url, bool self_test = true);

// LaneUrls (lanes.hpp) for the application's lanes.
std::vector<std::pair<std::string, std::string>> LaneUrls(const std::string& url);

}  // namespace tp
