#pragma once
// Template definitions for config.hpp.
#include <cmath>
#include <sstream>
#include <type_traits>

namespace tp {

template <class T>
T ConfigNode::Convert(const std::string& key, const YAML::Node& n, Range range) const {
  if (!n.IsScalar()) Fail(key, "expected a scalar value, got a " +
                                 std::string(n.IsMap() ? "map" : n.IsSequence() ? "list" : "null"));
  const std::string text = n.Scalar();
  T value{};
  try {
    if constexpr (std::is_same_v<T, bool>) {
      value = n.as<bool>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      value = text;
    } else if constexpr (std::is_integral_v<T>) {
      // yaml-cpp accepts "1.5" for int by truncation in some versions; refuse explicitly.
      size_t pos = 0;
      long long v = std::stoll(text, &pos, 0);
      if (pos != text.size()) throw std::invalid_argument("trailing characters");
      value = static_cast<T>(v);
    } else {
      size_t pos = 0;
      double v = std::stod(text, &pos);
      if (pos != text.size()) throw std::invalid_argument("trailing characters");
      value = static_cast<T>(v);
    }
  } catch (const std::exception&) {
    const char* want = std::is_same_v<T, bool>        ? "a boolean (true/false)"
                       : std::is_same_v<T, std::string> ? "a string"
                       : std::is_integral_v<T>          ? "an integer"
                                                        : "a number";
    Fail(key, "value '" + text + "' is not " + want);
  }
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    const double d = static_cast<double>(value);
    if (!std::isfinite(d)) Fail(key, "value '" + text + "' is not finite");
    if (d < range.min || d > range.max) {
      std::ostringstream os;
      os << "value " << text << " is out of range [" << range.min << ", " << range.max << "]";
      Fail(key, os.str());
    }
  }
  return value;
}

template <class T>
T ConfigNode::Get(const std::string& key, const T& fallback, Range range) const {
  YAML::Node n = Find(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return Convert<T>(key, n, range);
}

template <class T>
T ConfigNode::Require(const std::string& key, Range range) const {
  YAML::Node n = Find(key);
  if (!n.IsDefined() || n.IsNull()) Fail(key, "required key is missing; add it to the file");
  return Convert<T>(key, n, range);
}

}  // namespace tp
