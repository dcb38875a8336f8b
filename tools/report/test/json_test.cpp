#include <gtest/gtest.h>

#include <cmath>

#include "tools/report/json.hpp"

namespace tp::report {
namespace {

TEST(Json, RoundTripsNestedValuesAndKeepsKeyOrder) {
  Json j = Json::MakeObject();
  j.Set("zeta", 1.5);
  j.Set("alpha", "text with \"quotes\", \\ and \n newline");
  j.Set("flag", false);
  j.Set("none", Json());
  Json arr = Json::MakeArray();
  arr.Push(1);
  arr.Push(-2.25e-7);
  Json inner = Json::MakeObject();
  inner.Set("k", true);
  arr.Push(inner);
  j.Set("list", arr);
  for (int indent : {-1, 2}) {
    const Json back = Json::Parse(j.Dump(indent));
    ASSERT_TRUE(back.is_object());
    EXPECT_EQ(back.as_object().front().first, "zeta");
    EXPECT_DOUBLE_EQ(back.Get("zeta").as_number(), 1.5);
    EXPECT_EQ(back.Get("alpha").as_string(), "text with \"quotes\", \\ and \n newline");
    EXPECT_FALSE(back.Get("flag").as_bool());
    EXPECT_TRUE(back.Get("none").is_null());
    ASSERT_EQ(back.Get("list").as_array().size(), 3u);
    EXPECT_DOUBLE_EQ(back.Get("list").as_array()[1].as_number(), -2.25e-7);
    EXPECT_TRUE(back.Get("list").as_array()[2].Get("k").as_bool());
  }
}

TEST(Json, WritesNonFiniteNumbersAsNull) {
  Json j = Json::MakeObject();
  j.Set("nan", NAN);
  j.Set("inf", INFINITY);
  j.Set("helper", NumberOrNull(NAN));
  EXPECT_EQ(j.Dump(-1), R"({"nan":null,"inf":null,"helper":null})");
}

TEST(Json, SetReplacesAnExistingKey) {
  Json j = Json::MakeObject();
  j.Set("a", 1);
  j.Set("a", 2);
  EXPECT_EQ(j.as_object().size(), 1u);
  EXPECT_EQ(j.Get("a").as_number(), 2);
}

TEST(Json, RejectsMalformedInputWithTheOffset) {
  for (const char* bad : {"", "{", "{\"a\" 1}", "[1,]", "[1 2]", "nul", "\"open", "{\"a\":1} x", "{1:2}"}) {
    EXPECT_THROW(Json::Parse(bad), JsonError) << bad;
  }
  try {
    Json::Parse("[1, 2, ?]");
    FAIL();
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 7"), std::string::npos) << e.what();
  }
}

TEST(Json, AccessorsThrowOnTypeMismatch) {
  const Json j = Json::Parse(R"({"n": 1})");
  EXPECT_THROW(j.Get("n").as_string(), JsonError);
  EXPECT_THROW(j.Get("missing"), JsonError);
  EXPECT_EQ(j.Find("missing"), nullptr);
}

TEST(Json, DecodesUnicodeEscapes) {
  EXPECT_EQ(Json::Parse(R"("\u00e9\u0041")").as_string(), "\xc3\xa9" "A");
}

}  // namespace
}  // namespace tp::report
