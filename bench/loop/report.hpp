#pragma once
// What the timing benchmarks (bench/loop, bench/messaging) share: percentile summaries of samples
// and a small JSON writer for their results.
#include <cstdint>
#include <string>
#include <vector>

namespace tp::bench {

// Order statistics of a sample set; percentiles by the rule of tp::Percentile (loop.hpp):
// nearest rank, p_k = sorted[ceil(k n) - 1].
struct Summary {
  int64_t count = 0;
  double min = 0, mean = 0, p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0;
};

// Summarises values (copied and sorted; not for the real-time path). All zeros when empty.
Summary Summarize(std::vector<double> values);

// Median of values (0 when empty).
double Median(std::vector<double> values);

// Streaming JSON writer: nested objects and arrays, commas and escaping handled; non-finite
// numbers are written as null. Keys are only valid inside objects.
class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);
  JsonWriter& Value(double v);
  JsonWriter& Value(int64_t v);
  JsonWriter& Value(int v) { return Value(static_cast<int64_t>(v)); }
  JsonWriter& Value(bool v);
  JsonWriter& Value(const std::string& v);
  JsonWriter& Value(const char* v) { return Value(std::string(v)); }
  template <class T>
  JsonWriter& Field(const std::string& key, const T& v) {
    Key(key);
    return Value(v);
  }
  // Writes {count, min, mean, p50, p90, p99, p999, max} with every value multiplied by scale
  // (e.g. 1e6 for seconds -> microseconds).
  JsonWriter& SummaryObject(const std::string& key, const Summary& s, double scale);
  const std::string& str() const { return out_; }

 private:
  void Separate();
  void WriteString(const std::string& v);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

// Writes text to path ("-" or empty: stdout). Throws std::runtime_error naming the path.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace tp::bench
