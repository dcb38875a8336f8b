#include <gtest/gtest.h>

#include <random>

#include "common/can/can_frame.hpp"

namespace tp {
namespace {

TEST(CanFrame, RoundTripsThroughTheLcmMessage) {
  std::mt19937 rng(7);
  for (int k = 0; k < 1000; ++k) {
    CanFrame f;
    f.extended = rng() % 2;
    f.id = rng() % ((f.extended ? kCanExtendedIdMax : kCanStandardIdMax) + 1);
    f.rtr = rng() % 2;
    f.dlc = rng() % 9;
    for (int i = 0; i < f.dlc; ++i) f.data[i] = rng() % 256;
    can_frame_t m{};
    ToLcm(f, &m);
    CanFrame back;
    ASSERT_EQ(FromLcm(m, &back), nullptr);
    EXPECT_EQ(back, f);
  }
}

TEST(CanFrame, RejectsMalformedLcmMessages) {
  can_frame_t m{};
  m.id = 0x181;
  m.dlc = 2;
  CanFrame out;
  out.id = 99;
  m.dlc = 9;
  EXPECT_NE(FromLcm(m, &out), nullptr);
  m.dlc = -1;
  EXPECT_NE(FromLcm(m, &out), nullptr);
  m.dlc = 2;
  m.id = 0x800;  // 12 bits in a standard frame
  EXPECT_NE(FromLcm(m, &out), nullptr);
  m.extended = true;  // fine as an extended id
  EXPECT_EQ(FromLcm(m, &out), nullptr);
  m.id = -5;
  EXPECT_NE(FromLcm(m, &out), nullptr);
  m.id = 0x181;
  m.extended = false;
  m.data[5] = 1;  // beyond dlc
  EXPECT_NE(FromLcm(m, &out), nullptr);
  EXPECT_EQ(out.id, 0x800u);  // left alone by the failed conversions
}

}  // namespace
}  // namespace tp
