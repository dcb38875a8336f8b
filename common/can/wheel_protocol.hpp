#pragma once
// The wheel-module CAN protocol of the operator platform (docs/can_protocol.md): four steer-and-
// drive modules, nodes 1..4 = wheels FL, FR, RL, RR (wheel index 0..3), 11-bit identifiers,
// little-endian payloads. Per controller cycle: four SETPOINT frames, then one SYNC; on SYNC each
// module applies its latest setpoint and answers with one STATUS frame. Modules send a HEARTBEAT
// at 10 Hz. Encoders and decoders here are shared by tp-platform and the simulated modules.
#include <cstdint>

#include "common/can/can_frame.hpp"

namespace tp::wheelcan {

inline constexpr int kNumWheels = 4;
inline constexpr uint32_t kSyncId = 0x080;         // controller -> all, dlc 1: cycle counter
inline constexpr uint32_t kStatusBase = 0x180;     // + node: module -> controller, dlc 8
inline constexpr uint32_t kSetpointBase = 0x200;   // + node: controller -> module, dlc 6
inline constexpr uint32_t kHeartbeatBase = 0x700;  // + node: module -> controller, dlc 1
inline constexpr int kSyncDlc = 1, kStatusDlc = 8, kSetpointDlc = 6, kHeartbeatDlc = 1;
inline constexpr double kHeartbeatRateHz = 10.0;

// Payload scaling (int16, little-endian). The raw value -32768 is reserved and rejected.
inline constexpr double kAngleLsb = 1e-4;  // [rad] per count
inline constexpr double kSpeedLsb = 1e-3;  // [m/s] per count
inline constexpr double kAngleAbsMax = 3.1416;  // |angle| accepted [rad] (pi, rounded up)
inline constexpr double kSpeedAbsMax = 5.0;     // |speed| accepted [m/s]

// SETPOINT control byte.
inline constexpr uint8_t kControlEnable = 0x01;  // 0: module brakes to zero speed and holds its angle
inline constexpr uint8_t kControlKnownBits = kControlEnable;

// STATUS fault byte.
enum FaultBits : uint8_t {
  kFaultSteerOvercurrent = 0x01,
  kFaultDriveOvercurrent = 0x02,
  kFaultEncoder = 0x04,
  kFaultOvertemperature = 0x08,
  kFaultUndervoltage = 0x10,
  kFaultSteerLimit = 0x20,        // steering reached its mechanical range (informational)
  kFaultSetpointTimeout = 0x40,   // no setpoint within the module watchdog: braking (informational)
  kFaultInternal = 0x80,
};
// Faults that make the module unusable (the platform stops and latches).
inline constexpr uint8_t kFaultsFatal = kFaultSteerOvercurrent | kFaultDriveOvercurrent |
                                        kFaultEncoder | kFaultOvertemperature |
                                        kFaultUndervoltage | kFaultInternal;

// HEARTBEAT state byte (CANopen NMT states).
enum ModuleState : uint8_t { kStateBoot = 0x00, kStateStopped = 0x04, kStateOperational = 0x05,
                             kStatePreOperational = 0x7F };

struct Setpoint {
  double angle = 0;     // steering angle phi_i in P [rad], |.| <= kAngleAbsMax
  double speed = 0;     // wheel ground speed along the wheel heading [m/s], |.| <= kSpeedAbsMax
  bool enable = false;
  uint8_t counter = 0;  // rolling counter, +1 per cycle
};

struct Status {
  double angle = 0;      // measured steering angle [rad]
  double speed = 0;      // measured wheel ground speed [m/s]
  uint16_t encoder = 0;  // drive encoder count, wraps at 2^16
  uint8_t faults = 0;    // FaultBits
  uint8_t sync_counter = 0;  // counter of the SYNC this status answers
};

enum class Kind { kSync, kSetpoint, kStatus, kHeartbeat };

// One decoded frame. `wheel` is 0..3 for per-module frames, -1 for SYNC.
struct Message {
  Kind kind = Kind::kSync;
  int wheel = -1;
  uint8_t sync_counter = 0;  // kSync
  Setpoint setpoint;         // kSetpoint
  Status status;             // kStatus
  uint8_t state = 0;         // kHeartbeat (ModuleState)
};

enum class DecodeResult { kOk, kBadId, kBadLength, kBadValue, kBadFormat };

// Counts of decoded and rejected frames (rejections by reason).
struct ProtocolCounters {
  int64_t accepted = 0;
  int64_t bad_id = 0;      // unknown identifier, extended frame, or a frame meant for the other side
  int64_t bad_length = 0;  // dlc does not match the frame type
  int64_t bad_value = 0;   // reserved raw value, value out of range, undefined bits
  int64_t bad_format = 0;  // remote frame, malformed frame (see CheckCanFrame)
  int64_t rejected() const { return bad_id + bad_length + bad_value + bad_format; }
  void Count(DecodeResult r);
};

// Encoders. Values are clamped to the accepted range and non-finite values become 0, so every
// encoded frame decodes; wheel must be 0..3.
CanFrame EncodeSync(uint8_t counter);
CanFrame EncodeSetpoint(int wheel, const Setpoint& s);
CanFrame EncodeStatus(int wheel, const Status& s);
CanFrame EncodeHeartbeat(int wheel, uint8_t state);

// Decoders. Module side: accepts SYNC and SETPOINT only. Controller side: STATUS and HEARTBEAT
// only. Return kOk and fill *out, or the reason (and leave *out unspecified). Never allocate.
DecodeResult DecodeForModule(const CanFrame& f, Message* out);
DecodeResult DecodeForController(const CanFrame& f, Message* out);

// Worst-case length on the wire of one classic CAN data frame with `dlc` data bytes, including
// the maximum number of stuff bits (one per 4 bits after the first of the stuffed region
// SOF..CRC) and the 3-bit interframe space [bits].
int WorstCaseFrameBits(int dlc, bool extended = false);

struct BusLoad {
  double cycle_bits = 0;      // bits per controller cycle (setpoints, SYNC, status)
  double heartbeat_bits_per_s = 0;
  double bits_per_s = 0;
  double fraction = 0;        // of the bitrate
};
// Worst-case bus load of the protocol at a controller rate [Hz] on a bus of `bitrate` [bit/s].
BusLoad ComputeBusLoad(double rate_hz, double bitrate = 1e6);
inline constexpr double kBusLoadLimit = 0.60;  // design rule: stay below 60 % of the bus

}  // namespace tp::wheelcan
