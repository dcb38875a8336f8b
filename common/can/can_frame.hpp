#pragma once
// A classic CAN 2.0 frame and its conversion to and from the LCM carrier type tp::can_frame_t.
#include <cstdint>

#include "tp/can_frame_t.hpp"

namespace tp {

struct CanFrame {
  uint32_t id = 0;        // 11-bit identifier, or 29-bit when extended
  bool extended = false;  // 29-bit identifier
  bool rtr = false;       // remote transmission request
  uint8_t dlc = 0;        // data length 0..8
  uint8_t data[8] = {};   // payload; bytes beyond dlc are zero
};

inline constexpr uint32_t kCanStandardIdMax = 0x7FF;
inline constexpr uint32_t kCanExtendedIdMax = 0x1FFFFFFF;

// nullptr if `f` is a well-formed classic CAN frame (id fits its format, dlc <= 8, bytes beyond
// dlc zero), else a static string naming the defect. Never allocates.
const char* CheckCanFrame(const CanFrame& f);

// Copies `f` into an LCM message (utime and seq are left for the Publisher).
void ToLcm(const CanFrame& f, can_frame_t* out);
// Converts an LCM message into *out; returns nullptr on success, else the defect (negative id,
// dlc outside 0..8, id too large for its format, data beyond dlc not zero) and leaves *out alone.
const char* FromLcm(const can_frame_t& m, CanFrame* out);

bool operator==(const CanFrame& a, const CanFrame& b);

}  // namespace tp
