#pragma once
// report.json's values: nlohmann's JSON (Debian's nlohmann-json3-dev) with the keys kept in the
// order they were set, and the few helpers the report needs on top of it.
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace tp::report {

using Json = nlohmann::ordered_json;

// Malformed JSON, or JSON that is not what was expected.
struct JsonError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses text; throws JsonError with the library's message, which names the line and column.
Json ParseJson(const std::string& text);

// The member `key` of an object, or nullptr when j is no object or has no such member.
const Json* Find(const Json& j, const std::string& key);

// A number, or null when x is not finite (missing data). Dump writes non-finite numbers as null.
inline Json NumberOrNull(double x) { return x == x && x - x == 0 ? Json(x) : Json(); }

// {"left": l, "right": r}, each a number or null: the shape of every per-arm figure.
inline Json PerArm(double left, double right) {
  Json j = Json::object();
  j["left"] = NumberOrNull(left);
  j["right"] = NumberOrNull(right);
  return j;
}
// ... of counts: integers.
inline Json PerArm(int left, int right) {
  Json j = Json::object();
  j["left"] = left;
  j["right"] = right;
  return j;
}

}  // namespace tp::report
