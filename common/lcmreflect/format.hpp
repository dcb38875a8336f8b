#pragma once
// Printing decoded values: one leaf per flat path (CSV), JSON, and an indented text view.
#include <functional>
#include <string>
#include <string_view>

#include "common/lcmreflect/value.hpp"

namespace tp::lcmreflect {

// A leaf as text: integers in decimal, reals in the shortest form that reads back to the same
// value ("nan", "inf", "-inf" when not finite), booleans as `true_text`/`false_text`, strings raw.
std::string FormatLeaf(const Value& leaf, const char* true_text = "true",
                       const char* false_text = "false");

// Calls `visit` for every leaf, depth first in declaration order, with flat paths: members joined
// by '.', array elements as name[i] (name[i][j] for 2-d).
void Flatten(const Value& value, const std::function<void(const std::string&, const Value&)>& visit);

// The value as JSON: structs as objects in member order, arrays as lists; non-finite reals as the
// strings "nan", "inf", "-inf" (JSON has no literal for them).
std::string ToJson(const Value& value);

// Indented, human-readable view: one member per line with its comment from the .lcm file;
// arrays of numbers on one line; structs and arrays of structs expanded. `indent` spaces first.
std::string ToText(const Value& value, int indent = 0);

// JSON string literal of `s` (quotes included).
std::string JsonQuote(std::string_view s);
// A number for JSON: shortest round-trip form, or a quoted "nan"/"inf"/"-inf".
std::string JsonNumber(double v);
// One CSV cell (RFC 4180: quoted when it holds a comma, quote, CR or LF).
std::string CsvCell(std::string_view s);

}  // namespace tp::lcmreflect
