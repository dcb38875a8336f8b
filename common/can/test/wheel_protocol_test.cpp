#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/can/wheel_protocol.hpp"

namespace tp::wheelcan {
namespace {

TEST(WheelProtocol, SetpointsRoundTripWithinHalfAnLsb) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-kSpeedAbsMax, kSpeedAbsMax);
  for (int k = 0; k < 5000; ++k) {
    Setpoint s;
    s.angle = angle(rng);
    s.speed = speed(rng);
    s.enable = rng() % 2;
    s.counter = rng() % 256;
    const int wheel = k % kNumWheels;
    const CanFrame f = EncodeSetpoint(wheel, s);
    EXPECT_EQ(f.id, 0x201u + wheel);
    EXPECT_EQ(f.dlc, 6);
    Message m;
    ASSERT_EQ(DecodeForModule(f, &m), DecodeResult::kOk);
    EXPECT_EQ(m.kind, Kind::kSetpoint);
    EXPECT_EQ(m.wheel, wheel);
    EXPECT_NEAR(m.setpoint.angle, s.angle, 0.5 * kAngleLsb + 1e-12);
    EXPECT_NEAR(m.setpoint.speed, s.speed, 0.5 * kSpeedLsb + 1e-12);
    EXPECT_EQ(m.setpoint.enable, s.enable);
    EXPECT_EQ(m.setpoint.counter, s.counter);
  }
}

TEST(WheelProtocol, StatusAndHeartbeatRoundTrip) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-kSpeedAbsMax, kSpeedAbsMax);
  for (int k = 0; k < 5000; ++k) {
    Status s;
    s.angle = angle(rng);
    s.speed = speed(rng);
    s.encoder = rng() % 65536;
    s.faults = rng() % 256;
    s.sync_counter = rng() % 256;
    const int wheel = k % kNumWheels;
    Message m;
    ASSERT_EQ(DecodeForController(EncodeStatus(wheel, s), &m), DecodeResult::kOk);
    EXPECT_EQ(m.kind, Kind::kStatus);
    EXPECT_EQ(m.wheel, wheel);
    EXPECT_NEAR(m.status.angle, s.angle, 0.5 * kAngleLsb + 1e-12);
    EXPECT_NEAR(m.status.speed, s.speed, 0.5 * kSpeedLsb + 1e-12);
    EXPECT_EQ(m.status.encoder, s.encoder);
    EXPECT_EQ(m.status.faults, s.faults);
    EXPECT_EQ(m.status.sync_counter, s.sync_counter);
  }
  Message m;
  ASSERT_EQ(DecodeForController(EncodeHeartbeat(2, kStateOperational), &m), DecodeResult::kOk);
  EXPECT_EQ(m.kind, Kind::kHeartbeat);
  EXPECT_EQ(m.wheel, 2);
  EXPECT_EQ(m.state, kStateOperational);
  ASSERT_EQ(DecodeForModule(EncodeSync(77), &m), DecodeResult::kOk);
  EXPECT_EQ(m.kind, Kind::kSync);
  EXPECT_EQ(m.sync_counter, 77);
}

TEST(WheelProtocol, EncodingClampsOutOfRangeAndNonFiniteValues) {
  Setpoint s;
  s.angle = 10.0;
  s.speed = NAN;
  Message m;
  ASSERT_EQ(DecodeForModule(EncodeSetpoint(0, s), &m), DecodeResult::kOk);
  EXPECT_NEAR(m.setpoint.angle, kAngleAbsMax, kAngleLsb);
  EXPECT_EQ(m.setpoint.speed, 0.0);
  s.speed = -100;
  ASSERT_EQ(DecodeForModule(EncodeSetpoint(0, s), &m), DecodeResult::kOk);
  EXPECT_NEAR(m.setpoint.speed, -kSpeedAbsMax, kSpeedLsb);
}

TEST(WheelProtocol, RejectsWrongIdentifiers) {
  Message m;
  CanFrame f = EncodeSetpoint(0, Setpoint{});
  f.id = 0x200;  // node 0 does not exist
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadId);
  f.id = 0x205;  // node 5 does not exist
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadId);
  f.id = 0x201;
  f.extended = true;
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadId);
  // A status frame is not for the modules, a setpoint not for the controller.
  EXPECT_EQ(DecodeForModule(EncodeStatus(0, Status{}), &m), DecodeResult::kBadId);
  EXPECT_EQ(DecodeForController(EncodeSetpoint(0, Setpoint{}), &m), DecodeResult::kBadId);
  EXPECT_EQ(DecodeForController(EncodeSync(1), &m), DecodeResult::kBadId);
}

TEST(WheelProtocol, RejectsWrongLengths) {
  Message m;
  CanFrame f = EncodeSetpoint(1, Setpoint{});
  f.dlc = 5;
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadLength);
  f = EncodeStatus(1, Status{});
  f.dlc = 7;
  f.data[7] = 0;
  EXPECT_EQ(DecodeForController(f, &m), DecodeResult::kBadLength);
  f = EncodeSync(3);
  f.dlc = 2;
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadLength);
  f = EncodeHeartbeat(0, kStateOperational);
  f.dlc = 0;
  f.data[0] = 0;
  EXPECT_EQ(DecodeForController(f, &m), DecodeResult::kBadLength);
}

TEST(WheelProtocol, RejectsWrongValues) {
  Message m;
  CanFrame f = EncodeSetpoint(0, Setpoint{});
  f.data[0] = 0x00;  // angle raw = -32768: reserved
  f.data[1] = 0x80;
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadValue);
  f = EncodeSetpoint(0, Setpoint{});
  const int16_t too_fast = 6000;  // 6 m/s > 5 m/s
  f.data[2] = static_cast<uint8_t>(too_fast & 0xFF);
  f.data[3] = static_cast<uint8_t>(too_fast >> 8);
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadValue);
  f = EncodeSetpoint(0, Setpoint{});
  f.data[4] = 0x80;  // undefined control bit
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadValue);
  f = EncodeStatus(0, Status{});
  const int16_t beyond_pi = 31500;  // 3.15 rad
  f.data[0] = static_cast<uint8_t>(beyond_pi & 0xFF);
  f.data[1] = static_cast<uint8_t>(beyond_pi >> 8);
  EXPECT_EQ(DecodeForController(f, &m), DecodeResult::kBadValue);
  f = EncodeHeartbeat(0, 0x33);  // not an NMT state
  EXPECT_EQ(DecodeForController(f, &m), DecodeResult::kBadValue);
}

TEST(WheelProtocol, RejectsRemoteAndMalformedFrames) {
  Message m;
  CanFrame f = EncodeSync(1);
  f.rtr = true;
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadFormat);
  f = EncodeSync(1);
  f.data[4] = 9;  // beyond dlc
  EXPECT_EQ(DecodeForModule(f, &m), DecodeResult::kBadFormat);
}

TEST(WheelProtocol, CountsRejectionsByReason) {
  ProtocolCounters c;
  Message m;
  CanFrame bad_id = EncodeSync(0);
  bad_id.id = 0x123;
  CanFrame bad_len = EncodeSync(0);
  bad_len.dlc = 0;
  bad_len.data[0] = 0;
  c.Count(DecodeForModule(EncodeSync(0), &m));
  c.Count(DecodeForModule(bad_id, &m));
  c.Count(DecodeForModule(bad_len, &m));
  c.Count(DecodeForModule(bad_len, &m));
  EXPECT_EQ(c.accepted, 1);
  EXPECT_EQ(c.bad_id, 1);
  EXPECT_EQ(c.bad_length, 2);
  EXPECT_EQ(c.rejected(), 3);
}

// Worst-case frame lengths as tabulated by Davis et al., "Controller Area Network (CAN)
// schedulability analysis: refuted, revisited and revised" (2007): 11-bit ids
// 8n + 47 + floor((34 + 8n - 1) / 4), 29-bit ids 8n + 67 + floor((54 + 8n - 1) / 4).
TEST(BusLoad, FrameLengthsMatchTheWorstCaseFormula) {
  EXPECT_EQ(WorstCaseFrameBits(8), 135);
  EXPECT_EQ(WorstCaseFrameBits(0), 55);
  for (int n = 0; n <= 8; ++n) {
    EXPECT_EQ(WorstCaseFrameBits(n, false), 8 * n + 47 + (34 + 8 * n - 1) / 4);
    EXPECT_EQ(WorstCaseFrameBits(n, true), 8 * n + 67 + (54 + 8 * n - 1) / 4);
  }
  EXPECT_EQ(WorstCaseFrameBits(8, true), 160);
}

TEST(BusLoad, StaysBelowSixtyPercentAtTheChosenRate) {
  // Per cycle: 4 setpoints (dlc 6: 115 bits), 1 SYNC (dlc 1: 65), 4 status (dlc 8: 135).
  const BusLoad at250 = ComputeBusLoad(250.0);
  EXPECT_EQ(at250.cycle_bits, 4 * 115 + 65 + 4 * 135);
  EXPECT_EQ(at250.heartbeat_bits_per_s, 4 * 10 * 65);
  EXPECT_NEAR(at250.fraction, (250.0 * 1065 + 2600) / 1e6, 1e-12);
  EXPECT_LT(at250.fraction, kBusLoadLimit);
  EXPECT_NEAR(at250.fraction, 0.2689, 1e-4);
  // 500 Hz would still fit (53.5 %), 600 Hz would not.
  EXPECT_LT(ComputeBusLoad(500.0).fraction, kBusLoadLimit);
  EXPECT_GT(ComputeBusLoad(600.0).fraction, kBusLoadLimit);
  // Half the bitrate doubles the load.
  EXPECT_NEAR(ComputeBusLoad(250.0, 5e5).fraction, 2 * at250.fraction, 1e-12);
}

}  // namespace
}  // namespace tp::wheelcan
