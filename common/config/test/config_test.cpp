#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "common/config/config.hpp"

namespace tp {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ReadsScalarsSectionsListsAndDefaults) {
  auto c = ConfigNode::LoadString(R"(
mass_kg: 2.5
name: left
enabled: true
count: 4
admittance:
  damping: 30
limits: [1, 2, 3]
wheels:
  - {x: 0.3}
  - {x: -0.3}
)", "a.yaml");
  EXPECT_DOUBLE_EQ(c.Get("mass_kg", 1.0), 2.5);
  EXPECT_EQ(c.Require<std::string>("name"), "left");
  EXPECT_TRUE(c.Get("enabled", false));
  EXPECT_EQ(c.Get("count", 0), 4);
  EXPECT_DOUBLE_EQ(c.Get("admittance.damping", 0.0), 30);
  EXPECT_DOUBLE_EQ(c.Child("admittance").Get("damping", 0.0), 30);
  EXPECT_EQ(c.GetList("limits", {}, 3), (std::vector<double>{1, 2, 3}));
  auto wheels = c.Children("wheels");
  ASSERT_EQ(wheels.size(), 2u);
  EXPECT_DOUBLE_EQ(wheels[0].Get("x", 0.0), 0.3);
  EXPECT_DOUBLE_EQ(wheels[1].Get("x", 0.0), -0.3);
  EXPECT_DOUBLE_EQ(c.Get("absent", 7.0), 7.0);
  c.CheckAllKeysUsed();
}

TEST(Config, UnknownKeysAreErrorsThatNameFileAndKey) {
  auto c = ConfigNode::LoadString("mass_kg: 1\nadmittance: {damping: 3, dampnig: 4}\n", "arm.yaml");
  c.Get("mass_kg", 0.0);
  c.Get("admittance.damping", 0.0);
  const auto e = ErrorOf([&] { c.CheckAllKeysUsed(); });
  EXPECT_NE(e.find("arm.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("admittance.dampnig"), std::string::npos) << e;
}

TEST(Config, MissingRequiredKeyNamesTheKey) {
  auto c = ConfigNode::LoadString("a: 1\n", "x.yaml");
  const auto e = ErrorOf([&] { c.Require<double>("section.b"); });
  EXPECT_NE(e.find("x.yaml: key 'section.b'"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
}

TEST(Config, WrongTypesAreErrorsThatNameTheValue) {
  auto c = ConfigNode::LoadString("m: heavy\nn: 1.5\nb: maybe\ns: [1]\nl: [1, x]\n", "t.yaml");
  auto e = ErrorOf([&] { c.Get("m", 0.0); });
  EXPECT_NE(e.find("'heavy' is not a number"), std::string::npos) << e;
  e = ErrorOf([&] { c.Get("n", 0); });
  EXPECT_NE(e.find("'1.5' is not an integer"), std::string::npos) << e;
  e = ErrorOf([&] { c.Get("b", false); });
  EXPECT_NE(e.find("'maybe' is not a boolean"), std::string::npos) << e;
  e = ErrorOf([&] { c.Get("s", 0.0); });
  EXPECT_NE(e.find("expected a scalar"), std::string::npos) << e;
  e = ErrorOf([&] { c.GetList("l", {}); });
  EXPECT_NE(e.find("l[1]"), std::string::npos) << e;
}

TEST(Config, OutOfRangeValuesAreErrors) {
  auto c = ConfigNode::LoadString("mass_kg: -2\nx: inf\ny: .nan\nlist: [1, 2]\nmode: fast\n", "r.yaml");
  auto e = ErrorOf([&] { c.Get("mass_kg", 1.0, Range{0.1, 100}); });
  EXPECT_NE(e.find("r.yaml: key 'mass_kg': value -2 is out of range [0.1, 100]"), std::string::npos)
      << e;
  e = ErrorOf([&] { c.Get("x", 1.0); });
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  e = ErrorOf([&] { c.Get("y", 1.0); });
  EXPECT_NE(e.find("'.nan' is not a number"), std::string::npos) << e;
  e = ErrorOf([&] { c.GetList("list", {}, 3); });
  EXPECT_NE(e.find("expected 3 numbers, got 2"), std::string::npos) << e;
  e = ErrorOf([&] { c.GetChoice("mode", "slow", {"slow", "safe"}); });
  EXPECT_NE(e.find("'fast' is not one of: slow, safe"), std::string::npos) << e;
}

TEST(Config, SyntaxAndFileErrorsNameTheFile) {
  auto e = ErrorOf([] { ConfigNode::LoadString("a: [1, 2\n", "bad.yaml"); });
  EXPECT_NE(e.find("bad.yaml: YAML syntax error at line"), std::string::npos) << e;
  e = ErrorOf([] { ConfigNode::LoadFile("/nonexistent/file.yaml"); });
  EXPECT_NE(e.find("/nonexistent/file.yaml: cannot open"), std::string::npos) << e;
  e = ErrorOf([] { ConfigNode::LoadString("- 1\n- 2\n", "list.yaml"); });
  EXPECT_NE(e.find("top level must be a map"), std::string::npos) << e;
}

TEST(Config, AnEmptyFileGivesAllDefaults) {
  auto c = ConfigNode::LoadString("", "empty.yaml");
  EXPECT_DOUBLE_EQ(c.Get("x", 3.0), 3.0);
  c.CheckAllKeysUsed();
}

// A scratch TP_ROOT with config/scenarios/walk.yaml (restores TP_ROOT afterwards).
class NamedFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* r = std::getenv("TP_ROOT")) old_root_ = r;
    root_ = std::filesystem::temp_directory_path() / ("tp_named_" + std::to_string(::getpid()));
    std::filesystem::create_directories(root_ / "config" / "scenarios");
    std::ofstream(root_ / "config" / "scenarios" / "walk.yaml") << "name: walk\n";
    std::ofstream(root_ / "here.yaml") << "name: here\n";
    ::setenv("TP_ROOT", root_.c_str(), 1);
  }
  void TearDown() override {
    if (old_root_) ::setenv("TP_ROOT", old_root_->c_str(), 1);
    else ::unsetenv("TP_ROOT");
    std::filesystem::remove_all(root_);
  }
  std::filesystem::path root_;
  std::optional<std::string> old_root_;
};

TEST_F(NamedFiles, ABareNameIsLookedUpInItsConfigFolder) {
  EXPECT_EQ(ResolveNamedFile("walk", "scenarios"), (root_ / "config/scenarios/walk.yaml").string());
}

TEST_F(NamedFiles, APathIsUsedAsGivenAndNamedWhenMissing) {
  const std::string here = (root_ / "here.yaml").string();
  EXPECT_EQ(ResolveNamedFile(here, "scenarios"), here);
  const std::string e = ErrorOf([] { ResolveNamedFile("/some/dir/missing.yaml", "stacks"); });
  EXPECT_NE(e.find("/some/dir/missing.yaml: no such file"), std::string::npos) << e;
  EXPECT_EQ(e.find(".yaml.yaml"), std::string::npos) << e;
  // Ends in .yaml: a path relative to the working directory, not a name.
  EXPECT_NE(ErrorOf([] { ResolveNamedFile("walk.yaml", "scenarios"); }).find("walk.yaml: no such file"),
            std::string::npos);
}

TEST_F(NamedFiles, AnUnknownNameListsTheNamesThereAre) {
  const std::string e = ErrorOf([] { ResolveNamedFile("run", "scenarios"); });
  EXPECT_NE(e.find("config/scenarios/run.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("walk"), std::string::npos) << e;
}

}  // namespace
}  // namespace tp
