#include "common/tracking/dtrack.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Geometry>

namespace tp::dtrack {
namespace {

// A datagram written by hand from the format description (not by Write()): three 6d bodies, one of
// them not tracked, and line types the parser must skip.
const char kRecorded[] =
    "fr 123456\r\n"
    "ts 43200.125000\r\n"
    "6dcal 4\r\n"
    "3d 1 [5 1.000][1.0 2.0 3.0]\r\n"
    "6d 3 [0 1.000][1000.000 2000.000 1500.000 0.0000 0.0000 90.0000]"
    "[0.000000 1.000000 0.000000 -1.000000 0.000000 0.000000 0.000000 0.000000 1.000000] "
    "[1 0.850][-250.500 100.250 1750.000 90.0000 0.0000 0.0000]"
    "[1.000000 0.000000 0.000000 0.000000 0.000000 1.000000 0.000000 -1.000000 0.000000] "
    "[7 -1.000][0.000 0.000 0.000 0.0000 0.0000 0.0000]"
    "[0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000]\r\n"
    "6df2 1 1 [0 1.000 3 2][10.0 20.0 30.0][1 0 0 0 1 0 0 0 1][5][0.5 -0.5]\r\n";

Error ParseString(const std::string& s, Frame* f) { return Parse(s.data(), s.size(), f); }

TEST(DtrackParse, RecordedDatagramGivesTheWrittenPoses) {
  Frame f;
  ASSERT_EQ(ParseString(kRecorded, &f), Error::kNone);
  EXPECT_TRUE(f.has_frame);
  EXPECT_EQ(f.frame, 123456u);
  EXPECT_TRUE(f.has_timestamp);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 43200.125);
  EXPECT_EQ(f.num_calibrated, 4);
  EXPECT_EQ(f.skipped_lines, 2);  // 3d and 6df2
  ASSERT_EQ(f.num_bodies, 3);

  const Body& a = f.bodies[0];
  EXPECT_EQ(a.id, 0);
  EXPECT_TRUE(a.tracked);
  EXPECT_TRUE(a.has_angles);
  EXPECT_DOUBLE_EQ(a.quality, 1.0);
  EXPECT_TRUE(a.p_TB_mm.isApprox(Eigen::Vector3d(1000, 2000, 1500)));
  // 90 deg about z: the body's x axis points along the tracker's y axis.
  Eigen::Matrix3d Rz90;
  Rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(a.R_TB.isApprox(Rz90));
  EXPECT_DOUBLE_EQ(a.angles_deg.z(), 90.0);

  const Body& b = f.bodies[1];
  EXPECT_EQ(b.id, 1);
  EXPECT_DOUBLE_EQ(b.quality, 0.85);
  EXPECT_TRUE(b.p_TB_mm.isApprox(Eigen::Vector3d(-250.5, 100.25, 1750)));
  // 90 deg about x: the body's y axis points along the tracker's z axis.
  Eigen::Matrix3d Rx90;
  Rx90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE(b.R_TB.isApprox(Rx90));
  EXPECT_TRUE((b.R_TB * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));

  const Body& c = f.bodies[2];
  EXPECT_EQ(c.id, 7);
  EXPECT_FALSE(c.tracked);
}

TEST(DtrackParse, AcceptsThePositionOnlyFormOfNewerTrackers) {
  Frame f;
  ASSERT_EQ(ParseString("fr 5\n6d 1 [2 1.0][1 2 3][1 0 0 0 1 0 0 0 1]\n", &f), Error::kNone);
  ASSERT_EQ(f.num_bodies, 1);
  EXPECT_FALSE(f.bodies[0].has_angles);
  EXPECT_TRUE(f.bodies[0].p_TB_mm.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(f.num_calibrated, -1);
  EXPECT_FALSE(f.has_timestamp);
}

TEST(DtrackParse, AcceptsTrailingNulAndMissingFinalNewline) {
  Frame f;
  const std::string s("fr 7\r\n6d 0\0\0", 13);
  EXPECT_EQ(ParseString(s, &f), Error::kNone);
  EXPECT_EQ(f.frame, 7u);
  EXPECT_EQ(f.num_bodies, 0);
}

struct BadCase {
  const char* name;
  std::string datagram;
  Error expected;
};

const std::string kR = "[1 0 0 0 1 0 0 0 1]";

std::vector<BadCase> BadCases() {
  return {
      {"empty", "", Error::kEmpty},
      {"whitespace only", "  \r\n\r\n", Error::kEmpty},
      {"oversized", "fr 1\r\n" + std::string(kMaxDatagramBytes, ' '), Error::kOversized},
      {"binary byte", std::string("fr 1\r\n\x01\r\n"), Error::kMalformed},
      {"frame not a number", "fr abc\r\n", Error::kMalformed},
      {"frame with trailing junk", "fr 12x\r\n", Error::kMalformed},
      {"frame negative", "fr -3\r\n", Error::kMalformed},
      {"garbage line", "fr 1\r\n%%%\r\n", Error::kMalformed},
      {"cut inside a body", "fr 1\r\n6d 1 [0 1.000][1 2 3 0 0 0][1 0 0 0 1 0", Error::kTruncated},
      {"cut after the count", "fr 1\r\n6d 2 [0 1.000][1 2 3 0 0 0]" + kR, Error::kTruncated},
      {"count larger than bodies", "fr 1\r\n6d 2 [0 1.000][1 2 3 0 0 0]" + kR + "\r\nts 1.0\r\n",
       Error::kMalformed},
      {"nan quality", "fr 1\r\n6d 1 [0 nan][1 2 3 0 0 0]" + kR, Error::kNonFinite},
      {"inf position", "fr 1\r\n6d 1 [0 1.0][1 inf 3 0 0 0]" + kR, Error::kNonFinite},
      {"nan matrix entry", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0][1 0 0 0 nan 0 0 0 1]",
       Error::kNonFinite},
      {"nan timestamp", "fr 1\r\nts nan\r\n", Error::kNonFinite},
      {"overflowing number", "fr 1\r\n6d 1 [0 1.0][1e999 2 3 0 0 0]" + kR, Error::kOutOfRange},
      {"quality above one", "fr 1\r\n6d 1 [0 1.5][1 2 3 0 0 0]" + kR, Error::kOutOfRange},
      {"negative id", "fr 1\r\n6d 1 [-1 1.0][1 2 3 0 0 0]" + kR, Error::kOutOfRange},
      {"huge id", "fr 1\r\n6d 1 [123456 1.0][1 2 3 0 0 0]" + kR, Error::kOutOfRange},
      {"fractional id", "fr 1\r\n6d 1 [2.5 1.0][1 2 3 0 0 0]" + kR, Error::kMalformed},
      {"position beyond a kilometre", "fr 1\r\n6d 1 [0 1.0][1 2 3e7 0 0 0]" + kR,
       Error::kOutOfRange},
      {"angle beyond a turn", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 720 0]" + kR, Error::kOutOfRange},
      {"timestamp beyond a day", "fr 1\r\nts 90000.0\r\n", Error::kOutOfRange},
      {"negative body count", "fr 1\r\n6d -1\r\n", Error::kOutOfRange},
      {"scaled matrix", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0][2 0 0 0 2 0 0 0 2]",
       Error::kNotRotation},
      {"reflection", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0][-1 0 0 0 1 0 0 0 1]", Error::kNotRotation},
      {"too many bodies", "fr 1\r\n6d 65\r\n", Error::kTooManyBodies},
      {"duplicate body id",
       "fr 1\r\n6d 2 [3 1.0][1 2 3 0 0 0]" + kR + "[3 1.0][1 2 3 0 0 0]" + kR, Error::kDuplicate},
      {"two frame lines", "fr 1\r\nfr 2\r\n", Error::kDuplicate},
      {"two 6d lines", "fr 1\r\n6d 0\r\n6d 0\r\n", Error::kDuplicate},
      {"no frame line", "ts 1.0\r\n6d 0\r\n", Error::kMissingFrame},
      {"four numbers in the position block", "fr 1\r\n6d 1 [0 1.0][1 2 3 4]" + kR,
       Error::kMalformed},
      {"eight matrix entries", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0][1 0 0 0 1 0 0 0]",
       Error::kMalformed},
      {"ten matrix entries", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0][1 0 0 0 1 0 0 0 1 0]",
       Error::kMalformed},
      {"junk after the bodies", "fr 1\r\n6d 1 [0 1.0][1 2 3 0 0 0]" + kR + " xyz", Error::kMalformed},
      {"missing bracket", "fr 1\r\n6d 1 0 1.0][1 2 3 0 0 0]" + kR, Error::kMalformed},
      {"number glued to junk", "fr 1\r\n6d 1 [0 1.0][1.0x 2 3 0 0 0]" + kR, Error::kMalformed},
  };
}

TEST(DtrackParse, RejectsEveryMalformedCaseWithItsReason) {
  int counts[kNumErrors] = {};
  for (const BadCase& c : BadCases()) {
    Frame f;
    const Error e = ParseString(c.datagram, &f);
    EXPECT_EQ(e, c.expected) << c.name << ": got " << ErrorName(e) << ", expected "
                             << ErrorName(c.expected);
    ++counts[static_cast<int>(e)];
  }
  EXPECT_EQ(counts[static_cast<int>(Error::kNone)], 0);
  // Every reason except "none" is exercised at least once.
  for (int i = 1; i < kNumErrors; ++i) {
    EXPECT_GT(counts[i], 0) << ErrorName(static_cast<Error>(i)) << " never produced";
  }
}

TEST(DtrackParse, EveryCutInsideThe6dLineIsTruncated) {
  const std::string full = kRecorded;
  const size_t start = full.find("6d 3 ") + 5;  // after the count
  const size_t stop = full.find("\r\n6df2");
  for (size_t n = start; n < stop - 1; ++n) {  // the last ']' completes the record
    Frame f;
    const Error e = ParseString(full.substr(0, n), &f);
    EXPECT_EQ(e, Error::kTruncated) << "cut at " << n << ": " << full.substr(0, n);
  }
}

TEST(DtrackParse, SurvivesRandomMutationsWithoutReadingOutOfBounds) {
  // Every result is a defined reason; a mutated datagram is either valid or rejected. Run under
  // ASan/UBSan (TP_SANITIZE) this also proves bounded reads; the fuzzer extends it.
  std::mt19937 rng(7);
  const std::string base = kRecorded;
  const char alphabet[] = "0123456789.-+e []\r\n\tnaifr6dxyz\x01\x7f";
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t pos = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[pos] = alphabet[rng() % (sizeof(alphabet) - 1)]; break;
        case 1: s.erase(pos, 1 + rng() % 8); break;
        default: s.insert(pos, 1, alphabet[rng() % (sizeof(alphabet) - 1)]); break;
      }
      if (s.empty()) s = "x";
    }
    Frame f;
    const Error e = Parse(s.data(), s.size(), &f);
    ASSERT_LT(static_cast<int>(e), kNumErrors);
    if (e == Error::kNone) {
      ++accepted;
      ASSERT_LE(f.num_bodies, kMaxBodies);
      for (int b = 0; b < f.num_bodies; ++b) {
        if (!f.bodies[b].tracked) continue;
        ASSERT_TRUE(f.bodies[b].p_TB_mm.allFinite());
        ASSERT_TRUE(f.bodies[b].R_TB.allFinite());
      }
    } else {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 1000);
  EXPECT_GT(accepted, 10);  // some mutations only touch digits
}

TEST(DtrackAngles, MatchTheClosedFormOfRxRyRz) {
  const double eta = 30 * M_PI / 180, theta = -20 * M_PI / 180, phi = 45 * M_PI / 180;
  const double ce = std::cos(eta), se = std::sin(eta), ct = std::cos(theta), st = std::sin(theta),
               cp = std::cos(phi), sp = std::sin(phi);
  // Rx(eta) * Ry(theta) * Rz(phi) multiplied out by hand.
  Eigen::Matrix3d expected;
  expected << ct * cp, -ct * sp, st,                                 //
      se * st * cp + ce * sp, -se * st * sp + ce * cp, -se * ct,     //
      -ce * st * cp + se * sp, ce * st * sp + se * cp, ce * ct;
  const Eigen::Matrix3d R = RotationFromAnglesDeg(Eigen::Vector3d(30, -20, 45));
  EXPECT_TRUE(R.isApprox(expected, 1e-12));
  EXPECT_TRUE(AnglesDegFromRotation(R).isApprox(Eigen::Vector3d(30, -20, 45), 1e-10));
}

TEST(DtrackAngles, RoundTripOnRandomRotationsIncludingGimbalLock) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    EXPECT_TRUE(RotationFromAnglesDeg(AnglesDegFromRotation(R)).isApprox(R, 1e-9));
  }
  for (double theta : {90.0, -90.0}) {
    const Eigen::Matrix3d R = RotationFromAnglesDeg(Eigen::Vector3d(25, theta, 40));
    EXPECT_TRUE(RotationFromAnglesDeg(AnglesDegFromRotation(R)).isApprox(R, 1e-9));
  }
}

TEST(DtrackWrite, RoundTripsThroughTheParserWithinThePrintedPrecision) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  char buffer[kMaxDatagramBytes];
  for (int trial = 0; trial < 200; ++trial) {
    Frame in;
    in.frame = 1000 + static_cast<uint64_t>(trial);
    in.has_timestamp = true;
    in.timestamp_s = 40000.0 + 0.016667 * trial;
    in.num_calibrated = 5;
    in.num_bodies = 1 + trial % 5;
    for (int b = 0; b < in.num_bodies; ++b) {
      Body& body = in.bodies[b];
      body.id = b * 3;
      body.tracked = (trial + b) % 7 != 0;
      body.quality = body.tracked ? 1.0 : -1.0;
      body.has_angles = true;
      body.p_TB_mm = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3000.0;
      body.R_TB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
      body.angles_deg = AnglesDegFromRotation(body.R_TB);
    }
    const size_t n = Write(in, buffer, sizeof(buffer));
    ASSERT_GT(n, 0u);
    Frame out;
    ASSERT_EQ(Parse(buffer, n, &out), Error::kNone) << std::string(buffer, n);
    EXPECT_EQ(out.frame, in.frame);
    EXPECT_NEAR(out.timestamp_s, in.timestamp_s, 5e-7);
    EXPECT_EQ(out.num_calibrated, 5);
    ASSERT_EQ(out.num_bodies, in.num_bodies);
    for (int b = 0; b < in.num_bodies; ++b) {
      EXPECT_EQ(out.bodies[b].id, in.bodies[b].id);
      EXPECT_EQ(out.bodies[b].tracked, in.bodies[b].tracked);
      if (!in.bodies[b].tracked) continue;
      EXPECT_LE((out.bodies[b].p_TB_mm - in.bodies[b].p_TB_mm).cwiseAbs().maxCoeff(), 5e-4);
      EXPECT_LE((out.bodies[b].R_TB - in.bodies[b].R_TB).cwiseAbs().maxCoeff(), 5e-7);
      EXPECT_LE((out.bodies[b].angles_deg - in.bodies[b].angles_deg).cwiseAbs().maxCoeff(), 5e-5);
    }
  }
}

TEST(DtrackWrite, ReturnsZeroWhenTheBufferIsTooSmall) {
  Frame in;
  in.frame = 42;
  in.num_bodies = 2;
  in.bodies[0].tracked = true;
  in.bodies[0].quality = 1;
  in.bodies[1].id = 1;
  char buffer[1024];
  const size_t full = Write(in, buffer, sizeof(buffer));
  ASSERT_GT(full, 0u);
  for (size_t cap = 0; cap <= full; ++cap) EXPECT_EQ(Write(in, buffer, cap), 0u) << cap;
  EXPECT_EQ(Write(in, buffer, full + 1), full);
}

}  // namespace
}  // namespace tp::dtrack
