#include "common/lcmreflect/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/test/random_value.hpp"
#include "common/lcmreflect/value.hpp"

#define TP_INCLUDE_TYPES
#include "test_all_types.inc"
#undef TP_INCLUDE_TYPES

namespace tp::lcmreflect {
namespace {

using ::testing::HasSubstr;

const TypeRegistry& Reg() { return TypeRegistry::Builtin(); }

// Every project type: our fingerprint equals the one lcm-gen's C++ computes, and 50 random values
// encode to bytes that the generated decoder accepts and re-encodes identically, and decode back
// to the same value.
template <class Msg>
void CheckAgainstGenerated(const char* full_name) {
  SCOPED_TRACE(full_name);
  const StructDef* def = Reg().FindByName(full_name);
  ASSERT_NE(def, nullptr);
  EXPECT_EQ(def->fingerprint, static_cast<uint64_t>(Msg::getHash()));
  EXPECT_EQ(Reg().FindByFingerprint(def->fingerprint), def);
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const Value v = testing::RandomValue(*def, rng);
    const std::vector<uint8_t> ours = Encode(v);
    Msg msg;
    ASSERT_EQ(msg.decode(ours.data(), 0, static_cast<int>(ours.size())),
              static_cast<int>(ours.size()));
    ASSERT_EQ(msg.getEncodedSize(), static_cast<int>(ours.size()));
    std::vector<uint8_t> theirs(ours.size());
    ASSERT_EQ(msg.encode(theirs.data(), 0, static_cast<int>(theirs.size())),
              static_cast<int>(theirs.size()));
    EXPECT_EQ(ours, theirs);
    const Decoded back = Decode(Reg(), theirs.data(), theirs.size());
    ASSERT_TRUE(back.ok()) << back.error;
    EXPECT_EQ(back.type, def);
    EXPECT_EQ(ToJson(back.value), ToJson(v));
  }
}

TEST(Schema, FingerprintsAndEncodingsMatchLcmGenForEveryProjectType) {
#define TP_TYPE(name) CheckAgainstGenerated<tp::name>("tp." #name);
#include "test_all_types.inc"
#undef TP_TYPE
}

TEST(Schema, EmbedsEveryLcmFileOfTheProject) {
  const char* root = std::getenv("TP_ROOT");
  ASSERT_NE(root, nullptr);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(root) + "/lcmtypes"))
    if (e.path().extension() == ".lcm") {
      ++files;
      EXPECT_NE(Reg().FindByName("tp." + e.path().stem().string()), nullptr) << e.path();
    }
  EXPECT_EQ(static_cast<int>(Reg().types().size()), files);
}

TEST(Schema, FindsTypesByShortName) {
  EXPECT_EQ(Reg().FindByName("wrench_t"), Reg().FindByName("tp.wrench_t"));
  EXPECT_EQ(Reg().FindByName("no_such_t"), nullptr);
}

TEST(Schema, ParsesSharedTypesConstantsCommentsAndDimensions) {
  const auto defs = ParseLcm(R"(package demo;
// a comment line
struct a_t {
  int64_t utime;        // [us]
  double  q2, q3;       // SCARA angles [rad]
  const int8_t LEFT = 0, RIGHT = -1;
  int32_t n;
  /* block
     comment */
  b_t     items[n][3];  // nested
  string  names[2];
}
)",
                             "a.lcm");
  ASSERT_EQ(defs.size(), 1u);
  const StructDef& a = defs[0];
  EXPECT_EQ(a.full_name, "demo.a_t");
  ASSERT_EQ(a.members.size(), 6u);
  EXPECT_EQ(a.members[1].name, "q2");
  EXPECT_EQ(a.members[2].name, "q3");
  EXPECT_EQ(a.members[2].comment, "SCARA angles [rad]");
  EXPECT_EQ(a.members[0].comment, "[us]");
  ASSERT_EQ(a.constants.size(), 2u);
  EXPECT_EQ(a.constants[1].name, "RIGHT");
  EXPECT_EQ(a.constants[1].value, "-1");
  const Member& items = a.members[4];
  EXPECT_EQ(items.type, Primitive::kStruct);
  EXPECT_EQ(items.type_name, "demo.b_t");
  ASSERT_EQ(items.dims.size(), 2u);
  EXPECT_TRUE(items.dims[0].variable);
  EXPECT_EQ(items.dims[0].size_member, 3);
  EXPECT_FALSE(items.dims[1].variable);
  EXPECT_EQ(items.dims[1].size, 3);
  EXPECT_EQ(items.comment, "nested");
}

TEST(Schema, SyntaxErrorsNameFileAndLine) {
  EXPECT_THAT(
      [] { ParseLcm("package p;\nstruct s {\n  double x\n}\n", "bad.lcm"); },
      ::testing::ThrowsMessage<SchemaError>(HasSubstr("bad.lcm:4: expected ';', found '}'")));
  EXPECT_THAT([] { ParseLcm("struct s { double x[n]; }", "v.lcm"); },
              ::testing::ThrowsMessage<SchemaError>(HasSubstr("v.lcm:1: array size 'n'")));
  EXPECT_THAT([] { ParseLcm("struct s { double n; int8_t x[n]; }", "w.lcm"); },
              ::testing::ThrowsMessage<SchemaError>(HasSubstr("must be an integer scalar")));
  EXPECT_THAT([] { ParseLcm("struct s { double x; int8_t x; }", "d.lcm"); },
              ::testing::ThrowsMessage<SchemaError>(HasSubstr("duplicate name 'x'")));
  EXPECT_THAT([] { ParseLcm("struct s { double x; ", "e.lcm"); },
              ::testing::ThrowsMessage<SchemaError>(HasSubstr("unexpected end of file")));
  EXPECT_THAT([] { TypeRegistry::FromSources({{"u.lcm", "struct s { nope_t x; }"}}); },
              ::testing::ThrowsMessage<SchemaError>(HasSubstr("unknown type nope_t")));
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Schemas the project does not use yet (recursion, multi-dimensional variable arrays, types from
// another package, every primitive) against fingerprints from lcm-gen's Python output.
TEST(Schema, FingerprintsMatchLcmGenPythonForTrickySchemas) {
  const std::string sources[] = {
      "package zz;\nstruct node_t { int32_t n; node_t children[n]; string label; }\n",
      "package zz;\nstruct grid_t { int16_t rows; int8_t cols; float g[rows][cols]; "
      "double fixed[2][3]; byte raw[rows]; boolean b; int64_t big; string names[cols]; }\n",
      "package yy;\nstruct outer_t { zz.grid_t grids[2]; zz.node_t root; zz.grid_t one; "
      "int32_t k; zz.node_t many[k]; }\n"};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("lcmreflect_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<LcmSource> lcm;
  std::string files;
  for (size_t k = 0; k < std::size(sources); ++k) {
    const std::string path = (dir / ("t" + std::to_string(k) + ".lcm")).string();
    std::ofstream(path) << sources[k];
    lcm.push_back({path, sources[k]});
    files += " " + path;
  }
  const std::string out = (dir / "fp.txt").string();
  const std::string cmd = "cd " + dir.string() + " && lcm-gen --python" + files +
                          " >/dev/null && python3 -c 'import importlib\n"
                          "for n in (\"zz.node_t\", \"zz.grid_t\", \"yy.outer_t\"):\n"
                          "  t = getattr(importlib.import_module(n), n.split(\".\")[1])\n"
                          "  print(t._get_packed_fingerprint().hex())' > " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::istringstream lines(ReadAll(out));
  const TypeRegistry reg = TypeRegistry::FromSources(lcm);
  for (const char* name : {"zz.node_t", "zz.grid_t", "yy.outer_t"}) {
    std::string hex;
    lines >> hex;
    ASSERT_NE(reg.FindByName(name), nullptr) << name;
    EXPECT_EQ(FingerprintHex(reg.FindByName(name)->fingerprint), "0x" + hex) << name;
  }
  std::filesystem::remove_all(dir);
}

TEST(Schema, FilesGivenAtRunTimeReplaceBuiltinTypesOfTheSameName) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("lcmreflect_types_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "wrench_t.lcm") << "package tp; struct wrench_t { int64_t utime; int64_t seq; "
                                         "double force[3]; }";
  std::ofstream(dir / "extra_t.lcm") << "package other; struct extra_t { tp.wrench_t w; }";
  const TypeRegistry reg = TypeRegistry::BuiltinPlus({dir.string()});
  EXPECT_EQ(reg.types().size(), Reg().types().size() + 1);
  ASSERT_NE(reg.FindByName("tp.wrench_t"), nullptr);
  EXPECT_EQ(reg.FindByName("tp.wrench_t")->members.size(), 3u);
  EXPECT_NE(reg.FindByName("tp.wrench_t")->fingerprint, Reg().FindByName("tp.wrench_t")->fingerprint);
  ASSERT_NE(reg.FindByName("other.extra_t"), nullptr);
  EXPECT_THROW(TypeRegistry::BuiltinPlus({(dir / "missing").string()}), SchemaError);
  std::filesystem::remove_all(dir);
}

TEST(Schema, MinimumEncodedSizeCountsFixedPartsOnly) {
  const TypeRegistry reg = TypeRegistry::FromSources(
      {{"m.lcm", "struct m_t { int32_t n; double a[3]; string s; double v[n]; boolean b; }"}});
  EXPECT_EQ(reg.FindByName("m_t")->min_encoded_size, 4 + 24 + 5 + 0 + 1);
}

}  // namespace
}  // namespace tp::lcmreflect
