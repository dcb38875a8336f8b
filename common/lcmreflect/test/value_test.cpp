#include "common/lcmreflect/value.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <random>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/test/random_value.hpp"
#include "tp/haptic_state_t.hpp"
#include "tp/heartbeat_t.hpp"
#include "tp/remote_state_t.hpp"

namespace tp::lcmreflect {
namespace {

const TypeRegistry& Reg() { return TypeRegistry::Builtin(); }

template <class Msg>
std::vector<uint8_t> EncodeGenerated(const Msg& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

tp::remote_state_t SampleRemoteState() {
  tp::remote_state_t m{};
  m.utime = 1700000000123456;
  m.seq = 77;
  m.base_psi = -0.25;
  m.q_left[6] = 1.5;
  m.wrench_right[2] = -9.81;
  m.grasp_right = true;
  m.num_objects = 3;
  m.objects.resize(3);
  for (int k = 0; k < 3; ++k) {
    m.objects[k].name = "obj" + std::to_string(k);
    m.objects[k].p[0] = k;
    m.objects[k].p[2] = 0.5 * k;
    m.objects[k].quat[0] = 1;
    m.objects[k].quat[3] = -0.125 * k;
  }
  m.flags = int32_t{tp::remote_state_t::FLAG_HOLDING} | tp::remote_state_t::FLAG_ESTOP;
  return m;
}

tp::heartbeat_t SampleHeartbeat() {
  tp::heartbeat_t h{};
  h.utime = 5;
  h.seq = 6;
  h.process = "tp-haptic-arm-left";
  h.state = tp::heartbeat_t::RUNNING;
  h.status = "ok, \"fine\"";
  h.period_p99_s = 0.0011;
  h.rx_lost = -3;
  return h;
}

TEST(Decode, ReadsEveryFieldOfAGeneratedMessageByPath) {
  tp::haptic_state_t s{};
  s.utime = 123;
  s.seq = -4;
  s.side = tp::haptic_state_t::RIGHT;
  for (int k = 0; k < 7; ++k) s.q[k] = 0.1 * k - 0.3;
  s.p_WE_W[2] = 1.25;
  s.f_environment_W[5] = -2.5e-7;
  s.manipulability = 0.42;
  s.flags = int32_t{tp::haptic_state_t::FLAG_SINGULAR} | tp::haptic_state_t::FLAG_ESTOP;
  const auto bytes = EncodeGenerated(s);
  const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(d.type->full_name, "tp.haptic_state_t");
  EXPECT_EQ(FindPath(d.value, "utime")->i, 123);
  EXPECT_EQ(FindPath(d.value, "seq")->i, -4);
  EXPECT_EQ(FindPath(d.value, "side")->i, 1);
  for (int k = 0; k < 7; ++k)
    EXPECT_EQ(FindPath(d.value, "q[" + std::to_string(k) + "]")->d, s.q[k]);
  EXPECT_EQ(FindPath(d.value, "p_WE_W[2]")->d, 1.25);
  EXPECT_EQ(FindPath(d.value, "f_environment_W[5]")->d, -2.5e-7);
  EXPECT_EQ(FindPath(d.value, "manipulability")->d, 0.42);
  EXPECT_EQ(FindPath(d.value, "flags")->i, 8 | 32);
  EXPECT_EQ(FindPath(d.value, "q[7]"), nullptr);
  EXPECT_EQ(FindPath(d.value, "nope"), nullptr);
  EXPECT_EQ(FindPath(d.value, "q.x"), nullptr);
}

TEST(Decode, ReadsNestedVariableLengthArraysAndStrings) {
  const auto m = SampleRemoteState();
  const auto bytes = EncodeGenerated(m);
  const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(FindPath(d.value, "num_objects")->i, 3);
  ASSERT_EQ(FindPath(d.value, "objects")->items.size(), 3u);
  EXPECT_EQ(FindPath(d.value, "objects[2].name")->s, "obj2");
  EXPECT_EQ(FindPath(d.value, "objects[1].p[0]")->d, 1.0);
  EXPECT_EQ(FindPath(d.value, "objects[2].quat[3]")->d, -0.25);
  EXPECT_TRUE(FindPath(d.value, "grasp_right")->b);
  EXPECT_FALSE(FindPath(d.value, "grasp_left")->b);
  EXPECT_EQ(FindPath(d.value, "flags")->i, 9);
}

TEST(Decode, UnknownFingerprintIsReportedWithTheFingerprint) {
  const uint8_t bytes[] = {0xde, 0xad, 0xbe, 0xef, 0, 1, 2, 3, 9, 9, 9};
  const Decoded d = Decode(Reg(), bytes, sizeof(bytes));
  EXPECT_EQ(d.status, DecodeStatus::kUnknownType);
  EXPECT_EQ(d.fingerprint, 0xdeadbeef00010203ull);
  EXPECT_EQ(d.type, nullptr);
  EXPECT_NE(d.error.find("0xdeadbeef00010203"), std::string::npos);
  EXPECT_EQ(Decode(Reg(), bytes, 3).status, DecodeStatus::kError);
  EXPECT_EQ(Decode(Reg(), nullptr, 0).status, DecodeStatus::kError);
}

TEST(Decode, EveryTruncationAndAnyTrailingByteIsAnError) {
  for (const auto& bytes : {EncodeGenerated(SampleRemoteState()), EncodeGenerated(SampleHeartbeat())}) {
    for (size_t n = 0; n < bytes.size(); ++n) {
      const Decoded d = Decode(Reg(), bytes.data(), n);
      EXPECT_EQ(d.status, DecodeStatus::kError) << "prefix " << n;
      EXPECT_EQ(Check(Reg(), bytes.data(), n).status, DecodeStatus::kError);
      if (n >= 8) {
        EXPECT_NE(d.type, nullptr);
      }
    }
    auto longer = bytes;
    longer.push_back(0);
    const Decoded d = Decode(Reg(), longer.data(), longer.size());
    EXPECT_EQ(d.status, DecodeStatus::kError);
    EXPECT_NE(d.error.find("1 trailing byte"), std::string::npos) << d.error;
  }
}

TEST(Decode, HugeOrNegativeLengthsAreRejectedBeforeAnyWork) {
  auto m = SampleRemoteState();
  auto bytes = EncodeGenerated(m);
  // num_objects sits right after the two grasp booleans; find it by re-encoding with 0 objects.
  const auto def = Reg().FindByName("tp.remote_state_t");
  size_t offset = 8;
  for (const Member& mem : def->members) {
    if (mem.name == "num_objects") break;
    int64_t n = PrimitiveSize(mem.type);
    for (const Dim& d : mem.dims) n *= d.size;
    offset += n;
  }
  for (const uint32_t bad : {0x7fffffffu, 0x80000000u, 0xffffffffu, 1000000u}) {
    for (int k = 0; k < 4; ++k) bytes[offset + k] = static_cast<uint8_t>(bad >> (24 - 8 * k));
    const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
    EXPECT_EQ(d.status, DecodeStatus::kError) << bad;
    EXPECT_TRUE(d.error.find("truncated") != std::string::npos ||
                d.error.find("negative length") != std::string::npos)
        << d.error;
  }
}

TEST(Decode, BadStringLengthsAndMissingTerminatorsAreErrors) {
  auto bytes = EncodeGenerated(SampleHeartbeat());
  // process string length at offset 8 + 24 (hash; utime, seq, instance).
  const size_t at = 32;
  auto set_len = [&](int32_t n) {
    for (int k = 0; k < 4; ++k) bytes[at + k] = static_cast<uint8_t>(static_cast<uint32_t>(n) >> (24 - 8 * k));
  };
  set_len(0);
  EXPECT_NE(Decode(Reg(), bytes.data(), bytes.size()).error.find("bad string length 0"), std::string::npos);
  set_len(-7);
  EXPECT_EQ(Decode(Reg(), bytes.data(), bytes.size()).status, DecodeStatus::kError);
  set_len(5);  // "tp-h" + the 5th byte is 'a', not NUL
  EXPECT_NE(Decode(Reg(), bytes.data(), bytes.size()).error.find("not NUL-terminated"),
            std::string::npos);
}

// Fuzz-style: random mutations of valid messages never crash; whatever decodes re-encodes to bytes
// that decode to the same value, and Check() agrees with Decode() every time.
TEST(Decode, RandomCorruptionGivesErrorsOrConsistentValuesNeverCrashes) {
  std::mt19937_64 rng(7);
  std::vector<std::vector<uint8_t>> seeds;
  for (const auto& t : Reg().types()) seeds.push_back(Encode(testing::RandomValue(*t, rng, 4)));
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    auto bytes = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const int op = static_cast<int>(rng() % 3);
      if (op == 0 && !bytes.empty()) bytes[rng() % bytes.size()] = static_cast<uint8_t>(rng());
      if (op == 1 && !bytes.empty()) bytes.resize(rng() % bytes.size());
      if (op == 2) bytes.insert(bytes.begin() + (bytes.empty() ? 0 : rng() % bytes.size()),
                                static_cast<uint8_t>(rng()));
    }
    const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
    ASSERT_EQ(Check(Reg(), bytes.data(), bytes.size()).status, d.status);
    if (d.ok()) {
      ++accepted;
      const auto again = Encode(d.value);
      const Decoded d2 = Decode(Reg(), again.data(), again.size());
      ASSERT_TRUE(d2.ok());
      ASSERT_EQ(ToJson(d2.value), ToJson(d.value));
    } else {
      ++rejected;
      ASSERT_FALSE(d.error.empty());
    }
  }
  EXPECT_GT(accepted, 100);  // mutations inside numbers keep messages valid
  EXPECT_GT(rejected, 1000);
}

TEST(Decode, RecursiveTypesAreDepthLimited) {
  const TypeRegistry reg = TypeRegistry::FromSources(
      {{"n.lcm", "struct node_t { int32_t n; node_t kids[n]; }"}});
  const StructDef* node = reg.FindByName("node_t");
  // A chain 40 deep: each level has one child.
  std::vector<uint8_t> bytes;
  for (int k = 7; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(node->fingerprint >> (8 * k)));
  for (int level = 0; level < 40; ++level) bytes.insert(bytes.end(), {0, 0, 0, 1});
  bytes.insert(bytes.end(), {0, 0, 0, 0});
  const Decoded d = Decode(reg, bytes.data(), bytes.size());
  EXPECT_EQ(d.status, DecodeStatus::kError);
  EXPECT_NE(d.error.find("nesting deeper"), std::string::npos) << d.error;
  // 10 deep is fine.
  std::vector<uint8_t> ok(bytes.begin(), bytes.begin() + 8);
  for (int level = 0; level < 10; ++level) ok.insert(ok.end(), {0, 0, 0, 1});
  ok.insert(ok.end(), {0, 0, 0, 0});
  EXPECT_TRUE(Decode(reg, ok.data(), ok.size()).ok());
}

TEST(Decode, ElementsOfZeroSizeAreBoundedByTheWorkLimit) {
  const TypeRegistry reg =
      TypeRegistry::FromSources({{"e.lcm", "struct e_t { int32_t n; int32_t m; double x[n][m]; }"}});
  const StructDef* e = reg.FindByName("e_t");
  std::vector<uint8_t> bytes;
  for (int k = 7; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(e->fingerprint >> (8 * k)));
  bytes.insert(bytes.end(), {0x7f, 0xff, 0xff, 0xff, 0, 0, 0, 0});  // n = 2^31-1 rows of 0
  const Decoded d = Decode(reg, bytes.data(), bytes.size());
  EXPECT_EQ(d.status, DecodeStatus::kError);
  EXPECT_NE(d.error.find("too many elements"), std::string::npos) << d.error;
}

TEST(Decode, ReadsALeadingStringWithoutDecodingAndRejectsABadLength) {
  auto hb_msg = SampleHeartbeat();
  hb_msg.process = "tp-platform";
  auto bytes = EncodeGenerated(hb_msg);
  const StructDef* hb = Reg().FindByName("tp.heartbeat_t");
  EXPECT_EQ(ReadLeadingString(*hb, "process", bytes.data(), bytes.size()), "tp-platform");
  EXPECT_EQ(ReadLeadingString(*hb, "status", bytes.data(), bytes.size()), std::nullopt);  // after a string
  EXPECT_EQ(ReadLeadingString(*hb, "seq", bytes.data(), bytes.size()), std::nullopt);     // not a string
  EXPECT_EQ(ReadLeadingString(*hb, "process", bytes.data(), 30), std::nullopt);           // too short
  bytes[8 + 24 + 3] = 13;  // one byte longer than "tp-platform" and its NUL: no NUL at its end
  EXPECT_EQ(ReadLeadingString(*hb, "process", bytes.data(), bytes.size()), std::nullopt);
  bytes[8 + 24 + 3] = 0x7f;
  bytes[8 + 24 + 2] = 0x7f;  // longer than the message
  EXPECT_EQ(ReadLeadingString(*hb, "process", bytes.data(), bytes.size()), std::nullopt);
}

TEST(Decode, ReadsLeadingIntegersWithoutDecoding) {
  const auto bytes = EncodeGenerated(SampleHeartbeat());
  const StructDef* hb = Reg().FindByName("tp.heartbeat_t");
  EXPECT_EQ(ReadLeadingInteger(*hb, "utime", bytes.data(), bytes.size()), 5);
  EXPECT_EQ(ReadLeadingInteger(*hb, "seq", bytes.data(), bytes.size()), 6);
  EXPECT_EQ(ReadLeadingInteger(*hb, "state", bytes.data(), bytes.size()), std::nullopt);  // after a string
  EXPECT_EQ(ReadLeadingInteger(*hb, "seq", bytes.data(), 20), std::nullopt);            // too short
  EXPECT_EQ(ReadLeadingInteger(*hb, "period_p50_s", bytes.data(), bytes.size()), std::nullopt);
  tp::haptic_state_t s{};
  s.side = 1;
  s.flags = -2;
  const auto hs = EncodeGenerated(s);
  const StructDef* h = Reg().FindByName("tp.haptic_state_t");
  EXPECT_EQ(ReadLeadingInteger(*h, "side", hs.data(), hs.size()), 1);
  EXPECT_EQ(ReadLeadingInteger(*h, "flags", hs.data(), hs.size()), -2);  // after fixed arrays
}

TEST(Decode, EncodeRejectsValuesThatDoNotMatchTheirType) {
  const StructDef* rs = Reg().FindByName("tp.remote_state_t");
  Value v = MakeDefault(*rs);
  EXPECT_NO_THROW(Encode(v));
  FindPath(v, "num_objects")->i = 2;  // but objects is still empty
  EXPECT_THROW(Encode(v), std::invalid_argument);
  FindPath(v, "num_objects")->i = 0;
  FindPath(v, "q_left")->items.pop_back();
  EXPECT_THROW(Encode(v), std::invalid_argument);
}

TEST(Format, FlattensNestedArraysIntoDottedIndexedPaths) {
  const auto bytes = EncodeGenerated(SampleRemoteState());
  const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
  std::vector<std::string> paths;
  std::map<std::string, std::string> cells;
  Flatten(d.value, [&](const std::string& p, const Value& v) {
    paths.push_back(p);
    cells[p] = FormatLeaf(v, "1", "0");
  });
  EXPECT_EQ(paths.front(), "utime");
  EXPECT_EQ(paths[1], "seq");
  EXPECT_EQ(paths.back(), "flags");
  EXPECT_EQ(cells.at("objects[2].quat[3]"), "-0.25");
  EXPECT_EQ(cells.at("objects[0].name"), "obj0");
  EXPECT_EQ(cells.at("q_left[6]"), "1.5");
  EXPECT_EQ(cells.at("grasp_right"), "1");
  EXPECT_EQ(cells.at("utime"), "1700000000123456");
  // 10 scalars + 4 x 7 + 2 x 3 + 2 x 6 arrays + 2 booleans + num_objects + 3 x 8 + flags.
  EXPECT_EQ(paths.size(), 10u + 28 + 6 + 12 + 2 + 1 + 24 + 1);
}

TEST(Format, JsonIsValidAndKeepsValues) {
  const auto bytes = EncodeGenerated(SampleHeartbeat());
  const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
  const YAML::Node j = YAML::Load(ToJson(d.value));
  EXPECT_EQ(j["process"].as<std::string>(), "tp-haptic-arm-left");
  EXPECT_EQ(j["status"].as<std::string>(), "ok, \"fine\"");
  EXPECT_EQ(j["period_p99_s"].as<double>(), 0.0011);
  EXPECT_EQ(j["rx_lost"].as<int>(), -3);
  EXPECT_EQ(JsonNumber(NAN), "\"nan\"");
  EXPECT_EQ(JsonNumber(-INFINITY), "\"-inf\"");
  EXPECT_EQ(JsonQuote("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\n\\u0001\"");
  EXPECT_EQ(JsonQuote("\xc3\xbc"), "\"\xc3\xbc\"");          // valid UTF-8 passes
  EXPECT_EQ(JsonQuote("x\xff" "y"), "\"x\\ufffdy\"");        // invalid byte replaced
  EXPECT_EQ(JsonQuote("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");  // surrogate
}

TEST(Format, NumbersUseTheShortestFormThatReadsBack) {
  Value v;
  v.kind = Value::Kind::kReal;
  v.prim = Primitive::kDouble;
  v.d = 0.1;
  EXPECT_EQ(FormatLeaf(v), "0.1");
  v.d = 1.0 / 3.0;
  EXPECT_EQ(std::stod(FormatLeaf(v)), 1.0 / 3.0);
  v.prim = Primitive::kFloat;
  v.d = 0.1f;
  EXPECT_EQ(FormatLeaf(v), "0.1");
  v.d = NAN;
  EXPECT_EQ(FormatLeaf(v), "nan");
  EXPECT_EQ(CsvCell("plain"), "plain");
  EXPECT_EQ(CsvCell("a,\"b\""), "\"a,\"\"b\"\"\"");
}

TEST(Format, TextViewShowsNamesValuesAndComments) {
  const auto bytes = EncodeGenerated(SampleRemoteState());
  const Decoded d = Decode(Reg(), bytes.data(), bytes.size());
  const std::string text = ToText(d.value);
  EXPECT_NE(text.find("base_psi"), std::string::npos);
  EXPECT_NE(text.find("-0.25"), std::string::npos);
  EXPECT_NE(text.find("// X_W'B [m, m, rad]"), std::string::npos) << text;
  EXPECT_NE(text.find("objects[2]"), std::string::npos);
  EXPECT_NE(text.find("  name  \"obj1\""), std::string::npos) << text;
  EXPECT_NE(text.find("[0, 0, 0, 0, 0, 0, 1.5]"), std::string::npos) << text;
}

}  // namespace
}  // namespace tp::lcmreflect
