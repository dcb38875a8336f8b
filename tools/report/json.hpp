#pragma once
// A small JSON value (null, bool, number, string, array, object with ordered keys), with a writer and
// a strict parser. Enough for report.json; not a general-purpose library.
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace tp::report {

struct JsonError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Json {
 public:
  using Array = std::vector<Json>;
  using Object = std::vector<std::pair<std::string, Json>>;  // insertion order is kept

  Json() = default;  // null
  Json(std::nullptr_t) {}
  Json(bool b) : v_(b) {}
  Json(double d) : v_(d) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(int64_t i) : v_(static_cast<double>(i)) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  Json(Array a) : v_(std::move(a)) {}
  static Json MakeObject() { Json j; j.v_ = Object{}; return j; }
  static Json MakeArray() { Json j; j.v_ = Array{}; return j; }

  bool is_null() const { return std::holds_alternative<std::monostate>(v_); }
  bool is_bool() const { return std::holds_alternative<bool>(v_); }
  bool is_number() const { return std::holds_alternative<double>(v_); }
  bool is_string() const { return std::holds_alternative<std::string>(v_); }
  bool is_array() const { return std::holds_alternative<Array>(v_); }
  bool is_object() const { return std::holds_alternative<Object>(v_); }

  // Accessors throw JsonError on a type mismatch.
  bool as_bool() const;
  double as_number() const;
  const std::string& as_string() const;
  const Array& as_array() const;
  Array& as_array();
  const Object& as_object() const;

  // Object access: Set replaces an existing key or appends; Get throws when absent; Find returns null.
  Json& Set(const std::string& key, Json value);
  const Json& Get(const std::string& key) const;
  const Json* Find(const std::string& key) const;
  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  // Array append.
  void Push(Json value);

  // Non-finite numbers are written as null. indent < 0 writes one line.
  std::string Dump(int indent = 2) const;
  // Throws JsonError with the byte offset on malformed input.
  static Json Parse(const std::string& text);

 private:
  void DumpTo(std::string* out, int indent, int depth) const;
  std::variant<std::monostate, bool, double, std::string, Array, Object> v_;
};

// A number, or null when x is not finite (missing data).
inline Json NumberOrNull(double x) { return x == x && x - x == 0 ? Json(x) : Json(); }

}  // namespace tp::report
