#include "tools/report/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tp::report {

bool Json::as_bool() const {
  if (!is_bool()) throw JsonError("JSON value is not a boolean");
  return std::get<bool>(v_);
}
double Json::as_number() const {
  if (!is_number()) throw JsonError("JSON value is not a number");
  return std::get<double>(v_);
}
const std::string& Json::as_string() const {
  if (!is_string()) throw JsonError("JSON value is not a string");
  return std::get<std::string>(v_);
}
const Json::Array& Json::as_array() const {
  if (!is_array()) throw JsonError("JSON value is not an array");
  return std::get<Array>(v_);
}
Json::Array& Json::as_array() {
  if (!is_array()) throw JsonError("JSON value is not an array");
  return std::get<Array>(v_);
}
const Json::Object& Json::as_object() const {
  if (!is_object()) throw JsonError("JSON value is not an object");
  return std::get<Object>(v_);
}

Json& Json::Set(const std::string& key, Json value) {
  if (is_null()) v_ = Object{};
  if (!is_object()) throw JsonError("Set('" + key + "') on a JSON value that is not an object");
  auto& obj = std::get<Object>(v_);
  for (auto& kv : obj) {
    if (kv.first == key) {
      kv.second = std::move(value);
      return kv.second;
    }
  }
  obj.emplace_back(key, std::move(value));
  return obj.back().second;
}

const Json* Json::Find(const std::string& key) const {
  if (!is_object()) return nullptr;
  for (const auto& kv : std::get<Object>(v_))
    if (kv.first == key) return &kv.second;
  return nullptr;
}

const Json& Json::Get(const std::string& key) const {
  const Json* j = Find(key);
  if (!j) throw JsonError("JSON object has no key '" + key + "'");
  return *j;
}

void Json::Push(Json value) {
  if (is_null()) v_ = Array{};
  as_array().push_back(std::move(value));
}

namespace {

void DumpString(const std::string& s, std::string* out) {
  out->push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"': *out += "\\\""; break;
      case '\\': *out += "\\\\"; break;
      case '\n': *out += "\\n"; break;
      case '\r': *out += "\\r"; break;
      case '\t': *out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          *out += buf;
        } else {
          out->push_back(static_cast<char>(c));
        }
    }
  }
  out->push_back('"');
}

void DumpNumber(double d, std::string* out) {
  if (!std::isfinite(d)) {
    *out += "null";
    return;
  }
  char buf[32];
  if (d == std::floor(d) && std::fabs(d) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", d);
  } else {
    std::snprintf(buf, sizeof buf, "%.10g", d);
  }
  *out += buf;
}

void Newline(std::string* out, int indent, int depth) {
  if (indent < 0) return;
  out->push_back('\n');
  out->append(static_cast<size_t>(indent * depth), ' ');
}

class Parser {
 public:
  explicit Parser(const std::string& text) : s_(text) {}

  Json ParseDocument() {
    Json v = ParseValue(0);
    SkipSpace();
    if (i_ != s_.size()) Fail("trailing characters after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw JsonError("JSON parse error at byte " + std::to_string(i_) + ": " + what);
  }
  void SkipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t'))
      ++i_;
  }
  bool Consume(const char* word) {
    size_t n = 0;
    while (word[n]) ++n;
    if (s_.compare(i_, n, word) == 0) {
      i_ += n;
      return true;
    }
    return false;
  }
  Json ParseValue(int depth) {
    if (depth > 64) Fail("nesting deeper than 64");
    SkipSpace();
    if (i_ >= s_.size()) Fail("unexpected end of input");
    const char c = s_[i_];
    if (c == '{') return ParseObject(depth);
    if (c == '[') return ParseArray(depth);
    if (c == '"') return Json(ParseString());
    if (Consume("null")) return Json();
    if (Consume("true")) return Json(true);
    if (Consume("false")) return Json(false);
    if (c == '-' || (c >= '0' && c <= '9')) return Json(ParseNumber());
    Fail(std::string("unexpected character '") + c + "'");
  }
  Json ParseObject(int depth) {
    ++i_;  // {
    Json obj = Json::MakeObject();
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return obj;
    }
    while (true) {
      SkipSpace();
      if (i_ >= s_.size() || s_[i_] != '"') Fail("expected a string key");
      std::string key = ParseString();
      SkipSpace();
      if (i_ >= s_.size() || s_[i_] != ':') Fail("expected ':'");
      ++i_;
      obj.Set(key, ParseValue(depth + 1));
      SkipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return obj;
      }
      Fail("expected ',' or '}'");
    }
  }
  Json ParseArray(int depth) {
    ++i_;  // [
    Json arr = Json::MakeArray();
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return arr;
    }
    while (true) {
      arr.Push(ParseValue(depth + 1));
      SkipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return arr;
      }
      Fail("expected ',' or ']'");
    }
  }
  std::string ParseString() {
    ++i_;  // "
    std::string out;
    while (true) {
      if (i_ >= s_.size()) Fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) Fail("control character in string");
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (i_ >= s_.size()) Fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case '"': out.push_back('"'); break;
        case '\\': out.push_back('\\'); break;
        case '/': out.push_back('/'); break;
        case 'b': out.push_back('\b'); break;
        case 'f': out.push_back('\f'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case 'u': {
          if (i_ + 4 > s_.size()) Fail("truncated \\u escape");
          const unsigned long code = std::strtoul(s_.substr(i_, 4).c_str(), nullptr, 16);
          i_ += 4;
          // UTF-8 encode (basic multilingual plane; surrogate pairs are kept as two code points).
          if (code < 0x80) {
            out.push_back(static_cast<char>(code));
          } else if (code < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (code >> 6)));
            out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
          } else {
            out.push_back(static_cast<char>(0xE0 | (code >> 12)));
            out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
          }
          break;
        }
        default: Fail(std::string("bad escape '\\") + e + "'");
      }
    }
  }
  double ParseNumber() {
    const char* begin = s_.c_str() + i_;
    char* end = nullptr;
    const double d = std::strtod(begin, &end);
    if (end == begin) Fail("bad number");
    i_ += static_cast<size_t>(end - begin);
    return d;
  }

  const std::string& s_;
  size_t i_ = 0;
};

}  // namespace

void Json::DumpTo(std::string* out, int indent, int depth) const {
  if (is_null()) {
    *out += "null";
  } else if (is_bool()) {
    *out += std::get<bool>(v_) ? "true" : "false";
  } else if (is_number()) {
    DumpNumber(std::get<double>(v_), out);
  } else if (is_string()) {
    DumpString(std::get<std::string>(v_), out);
  } else if (is_array()) {
    const auto& a = std::get<Array>(v_);
    // Arrays of scalars stay on one line (positions, polylines).
    bool flat = true;
    for (const auto& e : a) flat = flat && !e.is_array() && !e.is_object();
    out->push_back('[');
    for (size_t k = 0; k < a.size(); ++k) {
      if (k) out->push_back(',');
      if (flat) {
        if (k && indent >= 0) out->push_back(' ');
      } else {
        Newline(out, indent, depth + 1);
      }
      a[k].DumpTo(out, indent, depth + 1);
    }
    if (!flat && !a.empty()) Newline(out, indent, depth);
    out->push_back(']');
  } else {
    const auto& o = std::get<Object>(v_);
    out->push_back('{');
    for (size_t k = 0; k < o.size(); ++k) {
      if (k) out->push_back(',');
      Newline(out, indent, depth + 1);
      DumpString(o[k].first, out);
      *out += indent >= 0 ? ": " : ":";
      o[k].second.DumpTo(out, indent, depth + 1);
    }
    if (!o.empty()) Newline(out, indent, depth);
    out->push_back('}');
  }
}

std::string Json::Dump(int indent) const {
  std::string out;
  DumpTo(&out, indent, 0);
  return out;
}

Json Json::Parse(const std::string& text) { return Parser(text).ParseDocument(); }

}  // namespace tp::report
