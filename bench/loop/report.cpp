#include "bench/loop/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "common/runtime/loop.hpp"

namespace tp::bench {

Summary Summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  std::vector<double> scratch(n);
  // The percentile rule of the loops' own statistics (common/runtime/loop.hpp).
  auto at = [&](double p) { return Percentile(v.data(), n, p, scratch.data()); };
  double sum = 0;
  for (double x : v) sum += x;
  s.count = static_cast<int64_t>(n);
  s.min = v.front();
  s.mean = sum / static_cast<double>(n);
  s.p50 = at(0.50);
  s.p90 = at(0.90);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.max = v.back();
  return s;
}

double Median(std::vector<double> v) { return Summarize(std::move(v)).p50; }

nlohmann::ordered_json* JsonWriter::Put(nlohmann::ordered_json v) {
  if (open_.empty()) {
    root_ = std::move(v);
    return &root_;
  }
  nlohmann::ordered_json& top = *open_.back();
  if (top.is_array()) {
    top.push_back(std::move(v));
    return &top.back();
  }
  nlohmann::ordered_json& slot = top[key_];
  slot = std::move(v);
  return &slot;
}

JsonWriter& JsonWriter::BeginObject() {
  open_.push_back(Put(nlohmann::ordered_json::object()));
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  open_.pop_back();
  if (open_.empty()) out_ = root_.dump(2) + "\n";
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  open_.push_back(Put(nlohmann::ordered_json::array()));
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  open_.pop_back();
  if (open_.empty()) out_ = root_.dump(2) + "\n";
  return *this;
}

JsonWriter& JsonWriter::Key(const std::string& key) {
  key_ = key;
  return *this;
}

JsonWriter& JsonWriter::Value(double v) {
  Put(v);
  return *this;
}

JsonWriter& JsonWriter::Value(int64_t v) {
  Put(v);
  return *this;
}

JsonWriter& JsonWriter::Value(bool v) {
  Put(v);
  return *this;
}

JsonWriter& JsonWriter::Value(const std::string& v) {
  Put(v);
  return *this;
}

JsonWriter& JsonWriter::SummaryObject(const std::string& key, const Summary& s, double scale) {
  Key(key).BeginObject();
  Field("count", s.count);
  Field("min", s.min * scale);
  Field("mean", s.mean * scale);
  Field("p50", s.p50 * scale);
  Field("p90", s.p90 * scale);
  Field("p99", s.p99 * scale);
  Field("p999", s.p999 * scale);
  Field("max", s.max * scale);
  return EndObject();
}

void WriteTextFile(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return;
  }
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path + ": check the directory exists");
  f << text;
  if (!f) throw std::runtime_error("write to " + path + " failed");
}

}  // namespace tp::bench
