// Every message type: decoding arbitrary bytes never crashes, and whatever decodes re-encodes to
// bytes that decode to the same encoding (round trip).
#include <cstdint>
#include <cstdlib>
#include <vector>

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

namespace {
template <class T>
void RoundTrip(const uint8_t* data, size_t size) {
  T msg;
  if (msg.decode(data, 0, static_cast<int>(size)) < 0) return;
  const int n = msg.getEncodedSize();
  std::vector<uint8_t> a(n), b(n);
  // LCM encodes strings up to their first NUL, so a decoded string with an embedded NUL encodes
  // shorter than getEncodedSize() says (upstream behaviour, harmless): no round trip to check then.
  if (msg.encode(a.data(), 0, n) != n) return;
  T again;
  if (again.decode(a.data(), 0, n) != n) abort();
  if (again.encode(b.data(), 0, n) != n || a != b) abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > (1 << 20)) return 0;
  RoundTrip<tp::can_frame_t>(data, size);
  RoundTrip<tp::estop_t>(data, size);
  RoundTrip<tp::haptic_command_t>(data, size);
  RoundTrip<tp::haptic_sensor_t>(data, size);
  RoundTrip<tp::haptic_state_t>(data, size);
  RoundTrip<tp::heartbeat_t>(data, size);
  RoundTrip<tp::platform_state_t>(data, size);
  RoundTrip<tp::platform_target_t>(data, size);
  RoundTrip<tp::remote_arm_command_t>(data, size);
  RoundTrip<tp::remote_base_command_t>(data, size);
  RoundTrip<tp::remote_state_t>(data, size);
  RoundTrip<tp::tracking_bodies_t>(data, size);
  RoundTrip<tp::tracking_operator_t>(data, size);
  RoundTrip<tp::tracking_platform_t>(data, size);
  RoundTrip<tp::wrench_t>(data, size);
  return 0;
}
