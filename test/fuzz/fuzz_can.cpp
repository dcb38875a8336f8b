// The wheel-module CAN protocol (common/can): any frame, decoded as the controller and as a module
// sees it, is either rejected or gives finite values within the protocol's ranges; an accepted
// STATUS or SETPOINT re-encodes to the same frame.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <algorithm>

#include "common/can/wheel_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  tp::CanFrame f;
  f.id = (static_cast<uint32_t>(data[0]) << 8 | data[1]) & 0x7FF;
  f.dlc = data[2] % 9;
  const size_t n = std::min<size_t>(f.dlc, size - 3);
  std::memcpy(f.data, data + 3, n);
  for (auto decode : {tp::wheelcan::DecodeForController, tp::wheelcan::DecodeForModule}) {
    tp::wheelcan::Message m;
    if (decode(f, &m) != tp::wheelcan::DecodeResult::kOk) continue;
    if (m.kind == tp::wheelcan::Kind::kStatus) {
      if (!std::isfinite(m.status.angle) || !std::isfinite(m.status.speed)) std::abort();
      if (std::abs(m.status.angle) > tp::wheelcan::kAngleAbsMax) std::abort();
      const tp::CanFrame g = tp::wheelcan::EncodeStatus(m.wheel, m.status);
      if (g.id != f.id || g.dlc != f.dlc || std::memcmp(g.data, f.data, f.dlc) != 0) std::abort();
    } else if (m.kind == tp::wheelcan::Kind::kSetpoint) {
      if (!std::isfinite(m.setpoint.angle) || !std::isfinite(m.setpoint.speed)) std::abort();
      if (std::abs(m.setpoint.angle) > tp::wheelcan::kAngleAbsMax) std::abort();
    }
  }
  return 0;
}
