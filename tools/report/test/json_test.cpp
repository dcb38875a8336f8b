#include <gtest/gtest.h>

#include <cmath>

#include "tools/report/json.hpp"

namespace tp::report {
namespace {

// What report.json relies on of the library and our helpers.
TEST(Json, KeepsTheKeyOrderAndRoundTrips) {
  Json j = Json::object();
  j["zeta"] = 1.5;
  j["alpha"] = "text with \"quotes\", \\ and \n newline";
  j["list"] = Json::array({1, -2.25e-7, Json::object({{"k", true}})});
  for (int indent : {-1, 2}) {
    const Json back = ParseJson(j.dump(indent));
    EXPECT_EQ(back.begin().key(), "zeta");
    EXPECT_EQ(back, j);
  }
}

TEST(Json, WritesNonFiniteNumbersAsNull) {
  Json j = Json::object();
  j["nan"] = NAN;
  j["inf"] = INFINITY;
  j["helper"] = NumberOrNull(NAN);
  j["finite"] = NumberOrNull(0.25);
  EXPECT_EQ(j.dump(), R"({"nan":null,"inf":null,"helper":null,"finite":0.25})");
}

TEST(Json, ParseErrorsNameThePlace) {
  for (const char* bad : {"", "{", "{\"a\" 1}", "[1,]", "nul", "{\"a\":1} x"}) {
    EXPECT_THROW(ParseJson(bad), JsonError) << bad;
  }
  try {
    ParseJson("[1, 2, ?]");
    FAIL();
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("column 8"), std::string::npos) << e.what();
  }
}

TEST(Json, FindGivesNullForAMissingKeyOrANonObject) {
  const Json j = ParseJson(R"({"n": 1, "list": [1]})");
  ASSERT_NE(Find(j, "n"), nullptr);
  EXPECT_EQ(Find(j, "n")->get<double>(), 1.0);
  EXPECT_EQ(Find(j, "missing"), nullptr);
  EXPECT_EQ(Find(j.at("list"), "n"), nullptr);
}

}  // namespace
}  // namespace tp::report
