#include "common/lcmreflect/format.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace tp::lcmreflect {
namespace {

std::string ShortestReal(double v, Primitive prim) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = prim == Primitive::kFloat
                     ? std::to_chars(buf, buf + sizeof(buf), static_cast<float>(v))
                     : std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

void FlattenInto(const Value& v, std::string& path,
                 const std::function<void(const std::string&, const Value&)>& visit) {
  const size_t keep = path.size();
  if (v.kind == Value::Kind::kStruct) {
    for (size_t k = 0; k < v.items.size(); ++k) {
      if (!path.empty()) path += '.';
      path += v.type->members[k].name;
      FlattenInto(v.items[k], path, visit);
      path.resize(keep);
    }
  } else if (v.kind == Value::Kind::kArray) {
    for (size_t k = 0; k < v.items.size(); ++k) {
      path += '[';
      path += std::to_string(k);
      path += ']';
      FlattenInto(v.items[k], path, visit);
      path.resize(keep);
    }
  } else {
    visit(path, v);
  }
}

void JsonInto(const Value& v, std::string& out) {
  switch (v.kind) {
    case Value::Kind::kStruct:
      out += '{';
      for (size_t k = 0; k < v.items.size(); ++k) {
        if (k) out += ',';
        out += JsonQuote(v.type->members[k].name);
        out += ':';
        JsonInto(v.items[k], out);
      }
      out += '}';
      return;
    case Value::Kind::kArray:
      out += '[';
      for (size_t k = 0; k < v.items.size(); ++k) {
        if (k) out += ',';
        JsonInto(v.items[k], out);
      }
      out += ']';
      return;
    case Value::Kind::kString: out += JsonQuote(v.s); return;
    case Value::Kind::kReal:
      out += std::isfinite(v.d) ? ShortestReal(v.d, v.prim) : JsonQuote(ShortestReal(v.d, v.prim));
      return;
    default: out += FormatLeaf(v); return;
  }
}

bool HoldsStructs(const Value& v) {
  if (v.kind == Value::Kind::kStruct) return true;
  if (v.kind != Value::Kind::kArray) return false;
  return v.prim == Primitive::kStruct;
}

// Inline form of a leaf or an array of leaves: 1.5, "name", [1, 2, 3], [[1, 2], [3, 4]].
void InlineInto(const Value& v, std::string& out) {
  if (v.kind == Value::Kind::kArray) {
    out += '[';
    for (size_t k = 0; k < v.items.size(); ++k) {
      if (k) out += ", ";
      InlineInto(v.items[k], out);
    }
    out += ']';
  } else if (v.kind == Value::Kind::kString) {
    out += JsonQuote(v.s);
  } else {
    out += FormatLeaf(v);
  }
}

void TextInto(const Value& v, int indent, std::string& out);

void MemberText(const std::string& name, size_t width, const Value& v, const std::string& comment,
                int indent, std::string& out) {
  if (HoldsStructs(v) && v.kind == Value::Kind::kStruct) {
    out.append(indent, ' ');
    out += name;
    if (!comment.empty()) out += "    // " + comment;
    out += '\n';
    TextInto(v, indent + 2, out);
  } else if (HoldsStructs(v) && !v.items.empty()) {
    for (size_t k = 0; k < v.items.size(); ++k)
      MemberText(name + "[" + std::to_string(k) + "]", width, v.items[k], k == 0 ? comment : "",
                 indent, out);
  } else {
    out.append(indent, ' ');
    out += name;
    out.append(width > name.size() ? width - name.size() : 0, ' ');
    out += "  ";
    InlineInto(v, out);
    if (!comment.empty()) out += "    // " + comment;
    out += '\n';
  }
}

void TextInto(const Value& v, int indent, std::string& out) {
  if (v.kind != Value::Kind::kStruct) {
    out.append(indent, ' ');
    InlineInto(v, out);
    out += '\n';
    return;
  }
  size_t width = 0;
  for (const Member& m : v.type->members) width = std::max(width, m.name.size());
  for (size_t k = 0; k < v.items.size(); ++k) {
    const Member& m = v.type->members[k];
    MemberText(m.name, width, v.items[k], m.comment, indent, out);
  }
}

}  // namespace

std::string FormatLeaf(const Value& v, const char* true_text, const char* false_text) {
  switch (v.kind) {
    case Value::Kind::kInt: return std::to_string(v.i);
    case Value::Kind::kReal: return ShortestReal(v.d, v.prim);
    case Value::Kind::kBool: return v.b ? true_text : false_text;
    case Value::Kind::kString: return v.s;
    default: return "";
  }
}

void Flatten(const Value& value,
             const std::function<void(const std::string&, const Value&)>& visit) {
  std::string path;
  FlattenInto(value, path, visit);
}

std::string ToJson(const Value& value) {
  std::string out;
  JsonInto(value, out);
  return out;
}

std::string ToText(const Value& value, int indent) {
  std::string out;
  TextInto(value, indent, out);
  return out;
}

// Length of the valid UTF-8 sequence starting at s[i] (1..4), or 0 when it is not valid.
static size_t Utf8Length(std::string_view s, size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  const unsigned char c1 = n > 1 ? static_cast<unsigned char>(s[i + 1]) : 0;
  if (n == 2 && c < 0xc2) return 0;                                   // overlong
  if (n == 3 && ((c == 0xe0 && c1 < 0xa0) || (c == 0xed && c1 >= 0xa0))) return 0;  // overlong, surrogate
  if (n == 4 && ((c == 0xf0 && c1 < 0x90) || c > 0xf4 || (c == 0xf4 && c1 >= 0x90))) return 0;
  return n;
}

std::string JsonQuote(std::string_view s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      const size_t n = Utf8Length(s, i);
      if (n == 0) {
        out += "\\ufffd";  // not UTF-8: the replacement character keeps the JSON valid
      } else {
        out.append(s.substr(i, n));
        i += n - 1;
      }
    } else if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

std::string JsonNumber(double v) {
  const std::string s = ShortestReal(v, Primitive::kDouble);
  return std::isfinite(v) ? s : JsonQuote(s);
}

std::string CsvCell(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace tp::lcmreflect
