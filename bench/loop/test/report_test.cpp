#include "bench/loop/report.hpp"

#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "common/runtime/loop.hpp"

namespace tp::bench {
namespace {

TEST(Summarize, GivesNearestRankPercentilesOfOneToAThousand) {
  std::vector<double> v(1000);
  std::iota(v.begin(), v.end(), 1.0);
  std::reverse(v.begin(), v.end());  // order must not matter
  const Summary s = Summarize(v);
  EXPECT_EQ(s.count, 1000);
  EXPECT_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.mean, 500.5);
  EXPECT_EQ(s.p50, 500);   // ceil(0.5 * 1000) = 500th value
  EXPECT_EQ(s.p90, 900);
  EXPECT_EQ(s.p99, 990);
  EXPECT_EQ(s.p999, 999);
  EXPECT_EQ(s.max, 1000);
}

TEST(Summarize, TakesTheLargestValueForTailPercentilesOfSmallSets) {
  const Summary s = Summarize({3.0, 1.0, 2.0});
  EXPECT_EQ(s.p50, 2.0);   // ceil(1.5) = 2nd
  EXPECT_EQ(s.p99, 3.0);
  EXPECT_EQ(s.p999, 3.0);
}

// One percentile rule for every figure: the benchmarks' summaries and the loops' own statistics
// (heartbeats) agree sample for sample.
TEST(Summarize, UsesThePercentileRuleOfTheLoops) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 1; n <= 60; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = u(rng);
    std::vector<double> scratch(n);
    const Summary s = Summarize(v);
    EXPECT_EQ(s.p50, Percentile(v.data(), v.size(), 0.50, scratch.data())) << n;
    EXPECT_EQ(s.p90, Percentile(v.data(), v.size(), 0.90, scratch.data())) << n;
    EXPECT_EQ(s.p99, Percentile(v.data(), v.size(), 0.99, scratch.data())) << n;
    EXPECT_EQ(s.p999, Percentile(v.data(), v.size(), 0.999, scratch.data())) << n;
  }
}

TEST(Summarize, IsAllZerosForNoSamples) {
  const Summary s = Summarize({});
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.p50, 0);
  EXPECT_EQ(s.max, 0);
}

TEST(Median, IsTheMiddleValue) { EXPECT_EQ(Median({5.0, 1.0, 9.0, 7.0, 3.0}), 5.0); }

TEST(JsonWriter, WritesNestedContainersInTheOrderWritten) {
  JsonWriter j;
  j.BeginObject();
  j.Field("a", 1);
  j.Key("list").BeginArray().Value(1.5).Value(true).BeginObject().Field("k", "v").EndObject().EndArray();
  j.Key("empty").BeginArray().EndArray();
  j.Field("s", "x");
  j.EndObject();
  const auto back = nlohmann::ordered_json::parse(j.str());
  const auto want = nlohmann::ordered_json::parse(
      R"({"a": 1, "list": [1.5, true, {"k": "v"}], "empty": [], "s": "x"})");
  EXPECT_EQ(back, want);
  EXPECT_EQ(back.begin().key(), "a");
  EXPECT_EQ(j.str().back(), '\n');
}

TEST(JsonWriter, EscapesStringsAndWritesNonFiniteNumbersAsNull) {
  JsonWriter j;
  j.BeginArray().Value("q\"b\\n\nt\t\x01").Value(NAN).Value(INFINITY).EndArray();
  EXPECT_NE(j.str().find("\\u0001"), std::string::npos) << j.str();
  const auto back = nlohmann::json::parse(j.str());
  EXPECT_EQ(back[0].get<std::string>(), "q\"b\\n\nt\t\x01");
  EXPECT_TRUE(back[1].is_null());
  EXPECT_TRUE(back[2].is_null());
}

TEST(JsonWriter, WritesSummariesScaled) {
  Summary s;
  s.count = 2;
  s.p50 = 1e-6;
  s.max = 2e-6;
  JsonWriter j;
  j.BeginObject().SummaryObject("t_us", s, 1e6).EndObject();
  const auto back = nlohmann::json::parse(j.str());
  EXPECT_DOUBLE_EQ(back["t_us"]["p50"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(back["t_us"]["max"].get<double>(), 2.0);
  EXPECT_EQ(back["t_us"]["count"].get<int>(), 2);
}

}  // namespace
}  // namespace tp::bench
