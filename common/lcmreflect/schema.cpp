#include "common/lcmreflect/schema.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace tp::lcmreflect {

const char* PrimitiveName(Primitive p) {
  switch (p) {
    case Primitive::kInt8: return "int8_t";
    case Primitive::kInt16: return "int16_t";
    case Primitive::kInt32: return "int32_t";
    case Primitive::kInt64: return "int64_t";
    case Primitive::kByte: return "byte";
    case Primitive::kFloat: return "float";
    case Primitive::kDouble: return "double";
    case Primitive::kString: return "string";
    case Primitive::kBoolean: return "boolean";
    case Primitive::kStruct: return "struct";
  }
  return "?";
}

int PrimitiveSize(Primitive p) {
  switch (p) {
    case Primitive::kInt8:
    case Primitive::kByte:
    case Primitive::kBoolean: return 1;
    case Primitive::kInt16: return 2;
    case Primitive::kInt32:
    case Primitive::kFloat: return 4;
    case Primitive::kInt64:
    case Primitive::kDouble: return 8;
    case Primitive::kString:
    case Primitive::kStruct: return 0;
  }
  return 0;
}

bool IsInteger(Primitive p) {
  return p == Primitive::kInt8 || p == Primitive::kInt16 || p == Primitive::kInt32 ||
         p == Primitive::kInt64 || p == Primitive::kByte;
}

int StructDef::MemberIndex(std::string_view member) const {
  for (size_t i = 0; i < members.size(); ++i)
    if (members[i].name == member) return static_cast<int>(i);
  return -1;
}

namespace {

bool ParsePrimitive(std::string_view word, Primitive* out) {
  static const std::pair<const char*, Primitive> kNames[] = {
      {"int8_t", Primitive::kInt8},   {"int16_t", Primitive::kInt16},
      {"int32_t", Primitive::kInt32}, {"int64_t", Primitive::kInt64},
      {"byte", Primitive::kByte},     {"float", Primitive::kFloat},
      {"double", Primitive::kDouble}, {"string", Primitive::kString},
      {"boolean", Primitive::kBoolean}};
  for (const auto& [name, p] : kNames) {
    if (word == name) {
      *out = p;
      return true;
    }
  }
  return false;
}

bool IsIdentifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool IsQualifiedName(std::string_view s) {
  size_t start = 0;
  while (true) {
    const size_t dot = s.find('.', start);
    if (!IsIdentifier(s.substr(start, dot == std::string_view::npos ? dot : dot - start)))
      return false;
    if (dot == std::string_view::npos) return true;
    start = dot + 1;
  }
}

struct Token {
  std::string text;
  int line = 0;
};

// Splits LCM source into words and the punctuation { } [ ] ; , = and collects // comments by
// line. Block comments are skipped.
class Lexer {
 public:
  Lexer(std::string_view text, std::string origin) : origin_(std::move(origin)) {
    int line = 1;
    size_t i = 0;
    while (i < text.size()) {
      const char c = text[i];
      if (c == '\n') {
        ++line;
        ++i;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
        size_t end = text.find('\n', i);
        if (end == std::string_view::npos) end = text.size();
        std::string comment(text.substr(i + 2, end - i - 2));
        const auto b = comment.find_first_not_of(" \t/");
        const auto e = comment.find_last_not_of(" \t\r");
        comments_[line] = b == std::string::npos ? "" : comment.substr(b, e - b + 1);
        i = end;
      } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
        const size_t end = text.find("*/", i + 2);
        if (end == std::string_view::npos) Fail(line, "unterminated /* comment");
        line += static_cast<int>(std::count(text.begin() + i, text.begin() + end, '\n'));
        i = end + 2;
      } else if (std::string_view("{}[];,=").find(c) != std::string_view::npos) {
        tokens_.push_back({std::string(1, c), line});
        ++i;
      } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ||
                 c == '+') {
        size_t j = i;
        while (j < text.size() &&
               (std::isalnum(static_cast<unsigned char>(text[j])) ||
                std::string_view("_.-+").find(text[j]) != std::string_view::npos))
          ++j;
        tokens_.push_back({std::string(text.substr(i, j - i)), line});
        i = j;
      } else {
        Fail(line, std::string("unexpected character '") + c + "'");
      }
    }
    last_line_ = line;
  }

  bool AtEnd() const { return pos_ >= tokens_.size(); }
  const Token& Peek() const {
    if (AtEnd()) Fail(last_line_, "unexpected end of file");
    return tokens_[pos_];
  }
  Token Next() {
    const Token& t = Peek();
    ++pos_;
    return t;
  }
  void Expect(const char* text) {
    const Token t = Next();
    if (t.text != text) Fail(t.line, "expected '" + std::string(text) + "', found '" + t.text + "'");
  }
  bool Accept(const char* text) {
    if (!AtEnd() && tokens_[pos_].text == text) {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string CommentOn(int line) const {
    auto it = comments_.find(line);
    return it == comments_.end() ? "" : it->second;
  }
  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw SchemaError(origin_ + ":" + std::to_string(line) + ": " + what);
  }

 private:
  std::string origin_;
  std::vector<Token> tokens_;
  std::map<int, std::string> comments_;
  size_t pos_ = 0;
  int last_line_ = 1;
};

std::string Qualify(const std::string& package, const std::string& name) {
  if (name.find('.') != std::string::npos || package.empty()) return name;
  return package + "." + name;
}

// `const TYPE NAME = VALUE, ...;` after the keyword `const`; names go into `names` (unique).
void ParseConstants(Lexer& lx, std::set<std::string>* names, StructDef* def) {
  const Token type = lx.Next();
  Primitive p;
  if (!ParsePrimitive(type.text, &p) || p == Primitive::kString || p == Primitive::kBoolean)
    lx.Fail(type.line, "constant type must be a number type, found '" + type.text + "'");
  do {
    const Token cname = lx.Next();
    if (!IsIdentifier(cname.text)) lx.Fail(cname.line, "bad constant name '" + cname.text + "'");
    if (!names->insert(cname.text).second) lx.Fail(cname.line, "duplicate name '" + cname.text + "'");
    lx.Expect("=");
    const Token value = lx.Next();
    def->constants.push_back({cname.text, p, value.text});
  } while (lx.Accept(","));
  lx.Expect(";");
}

// The size of one array dimension after `[`: a number, or an earlier integer scalar member.
Dim ParseDim(Lexer& lx, const StructDef& def) {
  const Token size = lx.Next();
  Dim d;
  d.size_text = size.text;
  if (std::isdigit(static_cast<unsigned char>(size.text[0]))) {
    errno = 0;
    char* end = nullptr;
    const long long n = std::strtoll(size.text.c_str(), &end, 10);
    if (*end != '\0' || errno != 0 || n < 0 || n > (1 << 24))
      lx.Fail(size.line, "bad array size '" + size.text + "'");
    d.size = n;
  } else {
    d.variable = true;
    d.size_member = def.MemberIndex(size.text);
    if (d.size_member < 0)
      lx.Fail(size.line, "array size '" + size.text + "' is not an earlier member");
    const Member& sm = def.members[d.size_member];
    if (!IsInteger(sm.type) || !sm.dims.empty())
      lx.Fail(size.line, "array size '" + size.text + "' must be an integer scalar member");
  }
  lx.Expect("]");
  return d;
}

// `TYPE NAME[dims], ...;`; names go into `names` (unique).
void ParseMembers(Lexer& lx, std::set<std::string>* names, StructDef* def) {
  const Token type = lx.Next();
  Member proto;
  if (!ParsePrimitive(type.text, &proto.type)) {
    if (!IsQualifiedName(type.text)) lx.Fail(type.line, "bad type name '" + type.text + "'");
    proto.type = Primitive::kStruct;
    proto.type_name = Qualify(def->package, type.text);
  }
  do {
    const Token mname = lx.Next();
    if (!IsIdentifier(mname.text)) lx.Fail(mname.line, "bad member name '" + mname.text + "'");
    if (!names->insert(mname.text).second) lx.Fail(mname.line, "duplicate name '" + mname.text + "'");
    Member m = proto;
    m.name = mname.text;
    m.comment = lx.CommentOn(mname.line);
    while (lx.Accept("[")) m.dims.push_back(ParseDim(lx, *def));
    def->members.push_back(std::move(m));
  } while (lx.Accept(","));
  lx.Expect(";");
}

void ParseStruct(Lexer& lx, const std::string& package, const std::string& origin,
                 std::vector<StructDef>* out) {
  StructDef def;
  const Token name = lx.Next();
  if (!IsQualifiedName(name.text)) lx.Fail(name.line, "bad struct name '" + name.text + "'");
  const size_t dot = name.text.rfind('.');
  def.package = dot == std::string::npos ? package : name.text.substr(0, dot);
  def.name = dot == std::string::npos ? name.text : name.text.substr(dot + 1);
  def.full_name = def.package.empty() ? def.name : def.package + "." + def.name;
  def.origin = origin;
  lx.Expect("{");
  std::set<std::string> names;
  while (!lx.Accept("}")) {
    if (lx.Accept("const")) {
      ParseConstants(lx, &names, &def);
    } else {
      ParseMembers(lx, &names, &def);
    }
  }
  out->push_back(std::move(def));
}

// lcm-gen: v = ((v << 8) ^ (v >> 55)) + c, on int64_t with an arithmetic shift and signed char c.
int64_t HashUpdate(int64_t v, char c) {
  const uint64_t shifted = static_cast<uint64_t>(v) << 8;
  const uint64_t mixed = shifted ^ static_cast<uint64_t>(v >> 55);
  return static_cast<int64_t>(mixed + static_cast<uint64_t>(static_cast<int64_t>(
                                          static_cast<signed char>(c))));
}

int64_t HashString(int64_t v, const std::string& s) {
  v = HashUpdate(v, static_cast<char>(s.size()));
  for (char c : s) v = HashUpdate(v, c);
  return v;
}

struct HashParent {
  const HashParent* parent;
  const StructDef* def;
};

// lcm-gen's recursive fingerprint: base hash plus the hashes of nested members, a type already on
// the path contributing 0, then rotated left by one bit.
uint64_t ComputeHash(const StructDef& def, const HashParent* parents) {
  for (const HashParent* p = parents; p; p = p->parent)
    if (p->def == &def) return 0;
  const HashParent here{parents, &def};
  uint64_t hash = def.base_hash;
  for (const Member& m : def.members)
    if (m.type == Primitive::kStruct) hash += ComputeHash(*m.nested, &here);
  return (hash << 1) + ((hash >> 63) & 1);
}

// Smallest encoding of a struct body, saturated at kSizeCap; a type on the current path counts 0
// (it can only recur through a variable-length array, or not be encodable at all).
constexpr int64_t kSizeCap = int64_t{1} << 40;
int64_t MinSize(const StructDef& def, std::vector<const StructDef*>* path) {
  if (std::find(path->begin(), path->end(), &def) != path->end()) return 0;
  path->push_back(&def);
  int64_t total = 0;
  for (const Member& m : def.members) {
    int64_t elem = m.type == Primitive::kString   ? 5
                   : m.type == Primitive::kStruct ? MinSize(*m.nested, path)
                                                  : PrimitiveSize(m.type);
    for (const Dim& d : m.dims)
      elem = d.variable ? 0 : (d.size != 0 && elem > kSizeCap / d.size) ? kSizeCap : elem * d.size;
    total = std::min(kSizeCap, total + elem);
  }
  path->pop_back();
  return total;
}

}  // namespace

std::vector<StructDef> ParseLcm(std::string_view text, const std::string& origin) {
  Lexer lx(text, origin);
  std::string package;
  std::vector<StructDef> out;
  if (lx.Accept("package")) {
    const Token p = lx.Next();
    if (!IsQualifiedName(p.text)) lx.Fail(p.line, "bad package name '" + p.text + "'");
    package = p.text;
    lx.Expect(";");
  }
  while (!lx.AtEnd()) {
    const Token t = lx.Next();
    if (t.text != "struct") lx.Fail(t.line, "expected 'struct', found '" + t.text + "'");
    ParseStruct(lx, package, origin, &out);
  }
  return out;
}

uint64_t StructBaseHash(const StructDef& def) {
  int64_t v = 0x12345678;
  for (const Member& m : def.members) {
    v = HashString(v, m.name);
    if (m.type != Primitive::kStruct) v = HashString(v, PrimitiveName(m.type));
    v = HashUpdate(v, static_cast<char>(m.dims.size()));
    for (const Dim& d : m.dims) {
      v = HashUpdate(v, d.variable ? 1 : 0);  // LCM_CONST = 0, LCM_VAR = 1
      v = HashString(v, d.size_text);
    }
  }
  return static_cast<uint64_t>(v);
}

TypeRegistry TypeRegistry::FromSources(const std::vector<LcmSource>& sources) {
  TypeRegistry reg;
  for (const LcmSource& src : sources) {
    for (StructDef& def : ParseLcm(src.text, src.origin)) {
      if (reg.by_name_.count(def.full_name))
        throw SchemaError(src.origin + ": type " + def.full_name + " is also defined in " +
                          reg.by_name_.at(def.full_name)->origin);
      reg.types_.push_back(std::make_unique<StructDef>(std::move(def)));
      reg.by_name_[reg.types_.back()->full_name] = reg.types_.back().get();
    }
  }
  for (auto& def : reg.types_) {
    for (Member& m : def->members) {
      if (m.type != Primitive::kStruct) continue;
      auto it = reg.by_name_.find(m.type_name);
      if (it == reg.by_name_.end())
        throw SchemaError(def->origin + ": member " + def->full_name + "." + m.name +
                          " has unknown type " + m.type_name);
      m.nested = it->second;
    }
    def->base_hash = StructBaseHash(*def);
  }
  for (auto& def : reg.types_) {
    std::vector<const StructDef*> path;
    def->min_encoded_size = MinSize(*def, &path);
    def->fingerprint = ComputeHash(*def, nullptr);
    reg.by_fingerprint_.emplace(def->fingerprint, def.get());  // first definition wins
  }
  // Short names, when unambiguous.
  std::map<std::string, int> short_count;
  for (auto& def : reg.types_) ++short_count[def->name];
  for (auto& def : reg.types_)
    if (short_count[def->name] == 1 && !reg.by_name_.count(def->name))
      reg.by_name_[def->name] = def.get();
  return reg;
}

const TypeRegistry& TypeRegistry::Builtin() {
  static const TypeRegistry reg = FromSources(BuiltinSources());
  return reg;
}

TypeRegistry TypeRegistry::BuiltinPlus(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<LcmSource> extra;
  std::set<std::string> extra_names;
  for (const std::string& p : paths) {
    std::vector<fs::path> files;
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.path().extension() == ".lcm") files.push_back(e.path());
      std::sort(files.begin(), files.end());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      throw SchemaError(p + ": no such file or folder of .lcm types");
    }
    for (const auto& f : files) {
      std::ifstream in(f);
      std::stringstream ss;
      ss << in.rdbuf();
      if (!in) throw SchemaError(f.string() + ": cannot read");
      for (const StructDef& def : ParseLcm(ss.str(), f.string())) extra_names.insert(def.full_name);
      extra.push_back({f.string(), ss.str()});
    }
  }
  // A type defined in a given file replaces the built-in type of the same name (e.g. to decode
  // an old log with the definitions it was recorded with).
  std::vector<LcmSource> sources;
  for (const LcmSource& s : BuiltinSources()) {
    bool replaced = false;
    for (const StructDef& def : ParseLcm(s.text, s.origin)) replaced |= extra_names.count(def.full_name) > 0;
    if (!replaced) sources.push_back(s);
  }
  sources.insert(sources.end(), extra.begin(), extra.end());
  return FromSources(sources);
}

const StructDef* TypeRegistry::FindByFingerprint(uint64_t fingerprint) const {
  auto it = by_fingerprint_.find(fingerprint);
  return it == by_fingerprint_.end() ? nullptr : it->second;
}

const StructDef* TypeRegistry::FindByName(std::string_view name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : it->second;
}

}  // namespace tp::lcmreflect
