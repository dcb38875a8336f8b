// LCM's C++ decoders write doubles through int64_t pointers (lcm_coretypes.h); with strict aliasing
// an optimising compiler may read a decoded double from before the decode. tp_lcmtypes therefore
// builds every user with -fno-strict-aliasing; this test fails without it (it did in
// two_sites_probe, which saw 0 instead of the decoded value).
#include <gtest/gtest.h>

#include <vector>

#include "tp/wrench_t.hpp"

namespace tp {
namespace {

TEST(LcmDecodeTest, OptimisedCodeSeesTheDecodedDoubles) {
  wrench_t m{};
  m.force[0] = 3;
  m.torque[0] = 7;
  m.valid = true;
  std::vector<uint8_t> buf(m.getEncodedSize());
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  wrench_t w{};
  ASSERT_EQ(w.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(static_cast<int>(w.torque[0]), 7);
  EXPECT_EQ(static_cast<int>(w.force[0]) + static_cast<int>(w.torque[0]), 10);
}

}  // namespace
}  // namespace tp
