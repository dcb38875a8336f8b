#pragma once
// What the timing benchmarks (bench/loop, bench/messaging) share: percentile summaries of samples
// and a streaming front end to nlohmann's JSON for their results.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

// Builds a JSON document in the order it is written (nested objects and arrays; keys only inside
// objects) and gives it as text once the outermost value is closed. The values, their escaping and
// formatting are nlohmann's; non-finite numbers are written as null.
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
  // Places v in the open container (or as the document) and returns where it went.
  nlohmann::ordered_json* Put(nlohmann::ordered_json v);
  nlohmann::ordered_json root_;
  std::vector<nlohmann::ordered_json*> open_;  // the open containers, innermost last
  std::string key_;                            // the key of the next value in an object
  std::string out_;
};

// Writes text to path ("-" or empty: stdout). Throws std::runtime_error naming the path.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace tp::bench
