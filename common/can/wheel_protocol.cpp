#include "common/can/wheel_protocol.hpp"

#include <algorithm>
#include <cmath>

namespace tp::wheelcan {
namespace {

constexpr int16_t kReserved = INT16_MIN;

int16_t ToRaw(double value, double lsb, double abs_max) {
  if (!std::isfinite(value)) value = 0;
  value = std::clamp(value, -abs_max, abs_max);
  return static_cast<int16_t>(std::lround(value / lsb));
}

// Decodes a scaled int16; false for the reserved value or |value| > abs_max.
bool FromRaw(int16_t raw, double lsb, double abs_max, double* out) {
  if (raw == kReserved) return false;
  const double v = raw * lsb;
  if (std::abs(v) > abs_max + 0.5 * lsb) return false;
  *out = v;
  return true;
}

void PutI16(uint8_t* p, int16_t v) {
  const uint16_t u = static_cast<uint16_t>(v);
  p[0] = static_cast<uint8_t>(u & 0xFF);
  p[1] = static_cast<uint8_t>(u >> 8);
}
void PutU16(uint8_t* p, uint16_t u) {
  p[0] = static_cast<uint8_t>(u & 0xFF);
  p[1] = static_cast<uint8_t>(u >> 8);
}
uint16_t GetU16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
int16_t GetI16(const uint8_t* p) { return static_cast<int16_t>(GetU16(p)); }

CanFrame Frame(uint32_t id, uint8_t dlc) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}

// Node (1..4) of a per-module identifier with base `base`, or -1.
int WheelOf(uint32_t id, uint32_t base) {
  return (id > base && id <= base + kNumWheels) ? static_cast<int>(id - base) - 1 : -1;
}

DecodeResult CheckCommon(const CanFrame& f) {
  if (CheckCanFrame(f) != nullptr || f.rtr) return DecodeResult::kBadFormat;
  if (f.extended) return DecodeResult::kBadId;
  return DecodeResult::kOk;
}

}  // namespace

void ProtocolCounters::Count(DecodeResult r) {
  switch (r) {
    case DecodeResult::kOk: ++accepted; break;
    case DecodeResult::kBadId: ++bad_id; break;
    case DecodeResult::kBadLength: ++bad_length; break;
    case DecodeResult::kBadValue: ++bad_value; break;
    case DecodeResult::kBadFormat: ++bad_format; break;
  }
}

CanFrame EncodeSync(uint8_t counter) {
  CanFrame f = Frame(kSyncId, kSyncDlc);
  f.data[0] = counter;
  return f;
}

CanFrame EncodeSetpoint(int wheel, const Setpoint& s) {
  CanFrame f = Frame(kSetpointBase + 1 + wheel, kSetpointDlc);
  PutI16(f.data + 0, ToRaw(s.angle, kAngleLsb, kAngleAbsMax));
  PutI16(f.data + 2, ToRaw(s.speed, kSpeedLsb, kSpeedAbsMax));
  f.data[4] = s.enable ? kControlEnable : 0;
  f.data[5] = s.counter;
  return f;
}

CanFrame EncodeStatus(int wheel, const Status& s) {
  CanFrame f = Frame(kStatusBase + 1 + wheel, kStatusDlc);
  PutI16(f.data + 0, ToRaw(s.angle, kAngleLsb, kAngleAbsMax));
  PutI16(f.data + 2, ToRaw(s.speed, kSpeedLsb, kSpeedAbsMax));
  PutU16(f.data + 4, s.encoder);
  f.data[6] = s.faults;
  f.data[7] = s.sync_counter;
  return f;
}

CanFrame EncodeHeartbeat(int wheel, uint8_t state) {
  CanFrame f = Frame(kHeartbeatBase + 1 + wheel, kHeartbeatDlc);
  f.data[0] = state;
  return f;
}

DecodeResult DecodeForModule(const CanFrame& f, Message* out) {
  if (DecodeResult r = CheckCommon(f); r != DecodeResult::kOk) return r;
  if (f.id == kSyncId) {
    if (f.dlc != kSyncDlc) return DecodeResult::kBadLength;
    out->kind = Kind::kSync;
    out->wheel = -1;
    out->sync_counter = f.data[0];
    return DecodeResult::kOk;
  }
  const int wheel = WheelOf(f.id, kSetpointBase);
  if (wheel < 0) return DecodeResult::kBadId;
  if (f.dlc != kSetpointDlc) return DecodeResult::kBadLength;
  Setpoint s;
  if (!FromRaw(GetI16(f.data + 0), kAngleLsb, kAngleAbsMax, &s.angle) ||
      !FromRaw(GetI16(f.data + 2), kSpeedLsb, kSpeedAbsMax, &s.speed) ||
      (f.data[4] & ~kControlKnownBits) != 0) {
    return DecodeResult::kBadValue;
  }
  s.enable = (f.data[4] & kControlEnable) != 0;
  s.counter = f.data[5];
  out->kind = Kind::kSetpoint;
  out->wheel = wheel;
  out->setpoint = s;
  return DecodeResult::kOk;
}

DecodeResult DecodeForController(const CanFrame& f, Message* out) {
  if (DecodeResult r = CheckCommon(f); r != DecodeResult::kOk) return r;
  if (int wheel = WheelOf(f.id, kStatusBase); wheel >= 0) {
    if (f.dlc != kStatusDlc) return DecodeResult::kBadLength;
    Status s;
    if (!FromRaw(GetI16(f.data + 0), kAngleLsb, kAngleAbsMax, &s.angle) ||
        !FromRaw(GetI16(f.data + 2), kSpeedLsb, kSpeedAbsMax, &s.speed)) {
      return DecodeResult::kBadValue;
    }
    s.encoder = GetU16(f.data + 4);
    s.faults = f.data[6];
    s.sync_counter = f.data[7];
    out->kind = Kind::kStatus;
    out->wheel = wheel;
    out->status = s;
    return DecodeResult::kOk;
  }
  if (int wheel = WheelOf(f.id, kHeartbeatBase); wheel >= 0) {
    if (f.dlc != kHeartbeatDlc) return DecodeResult::kBadLength;
    const uint8_t st = f.data[0];
    if (st != kStateBoot && st != kStateStopped && st != kStateOperational &&
        st != kStatePreOperational) {
      return DecodeResult::kBadValue;
    }
    out->kind = Kind::kHeartbeat;
    out->wheel = wheel;
    out->state = st;
    return DecodeResult::kOk;
  }
  return DecodeResult::kBadId;
}

int WorstCaseFrameBits(int dlc, bool extended) {
  // SOF 1, arbitration + control (11-bit: ID 11, RTR 1, IDE 1, r0 1, DLC 4 = 18;
  // 29-bit: ID 11, SRR 1, IDE 1, ID 18, RTR 1, r1 1, r0 1, DLC 4 = 38), data 8*dlc, CRC 15.
  const int stuffed = 1 + (extended ? 38 : 18) + 8 * dlc + 15;
  // Worst case: a stuff bit after the first 5 equal bits and then after every 4 more.
  const int stuff_bits = (stuffed - 1) / 4;
  // CRC delimiter 1, ACK slot + delimiter 2, EOF 7, interframe space 3 (not stuffed).
  return stuffed + stuff_bits + 1 + 2 + 7 + 3;
}

BusLoad ComputeBusLoad(double rate_hz, double bitrate) {
  BusLoad b;
  b.cycle_bits = kNumWheels * WorstCaseFrameBits(kSetpointDlc) + WorstCaseFrameBits(kSyncDlc) +
                 kNumWheels * WorstCaseFrameBits(kStatusDlc);
  b.heartbeat_bits_per_s = kNumWheels * kHeartbeatRateHz * WorstCaseFrameBits(kHeartbeatDlc);
  b.bits_per_s = rate_hz * b.cycle_bits + b.heartbeat_bits_per_s;
  b.fraction = b.bits_per_s / bitrate;
  return b;
}

}  // namespace tp::wheelcan
