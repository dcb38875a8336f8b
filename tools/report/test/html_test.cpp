#include "tools/report/html.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace tp::report {
namespace {

TEST(Html, Base64MatchesTheRfc4648TestVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(Html, EscapesTextAndEmbedsEachPictureOrNamesTheOneItCannotRead) {
  const auto dir = std::filesystem::temp_directory_path() / "tp_html_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "a.png").string();
  std::ofstream(png, std::ios::binary) << "foo";
  Json run = Json::object();
  run["strategy"] = "manipulability";
  run["scenario"] = "<script>";
  Json report = Json::object();
  report["runs"] = Json::array({run});
  const std::string html = FormatHtml(report, {png, (dir / "missing.png").string()},
                                      {{"manifest", "note: a & b"}});
  EXPECT_NE(html.find("src=\"data:image/png;base64,Zm9v\""), std::string::npos);
  EXPECT_NE(html.find("missing.png could not be read"), std::string::npos);
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;script&gt;</td>"), std::string::npos);
  EXPECT_NE(html.find("note: a &amp; b"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tp::report
