#include "common/can/can_frame.hpp"

#include <cstring>

namespace tp {

const char* CheckCanFrame(const CanFrame& f) {
  if (f.dlc > 8) return "dlc > 8";
  if (f.id > (f.extended ? kCanExtendedIdMax : kCanStandardIdMax)) {
    return f.extended ? "id does not fit 29 bits" : "id does not fit 11 bits";
  }
  for (int i = f.dlc; i < 8; ++i)
    if (f.data[i] != 0) return "data beyond dlc not zero";
  return nullptr;
}

void ToLcm(const CanFrame& f, can_frame_t* out) {
  out->id = static_cast<int32_t>(f.id);
  out->extended = f.extended;
  out->rtr = f.rtr;
  out->dlc = static_cast<int8_t>(f.dlc);
  for (int i = 0; i < 8; ++i) out->data[i] = f.data[i];
}

const char* FromLcm(const can_frame_t& m, CanFrame* out) {
  if (m.id < 0) return "negative id";
  if (m.dlc < 0 || m.dlc > 8) return "dlc outside 0..8";
  CanFrame f;
  f.id = static_cast<uint32_t>(m.id);
  f.extended = m.extended;
  f.rtr = m.rtr;
  f.dlc = static_cast<uint8_t>(m.dlc);
  for (int i = 0; i < 8; ++i) f.data[i] = m.data[i];
  if (const char* reason = CheckCanFrame(f)) return reason;
  *out = f;
  return nullptr;
}

bool operator==(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.rtr == b.rtr && a.dlc == b.dlc &&
         std::memcmp(a.data, b.data, 8) == 0;
}

}  // namespace tp
