#include "common/lcmreflect/value.hpp"

#include <charconv>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace tp::lcmreflect {
namespace {

constexpr int kMaxDepth = 32;

uint64_t LoadBigEndian(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int k = 0; k < n; ++k) v = (v << 8) | p[k];
  return v;
}

int64_t SignExtend(uint64_t v, int bytes) {
  if (bytes == 8) return static_cast<int64_t>(v);
  const int shift = 64 - 8 * bytes;
  return static_cast<int64_t>(v << shift) >> shift;
}

// Walks an encoded body. kBuild = false only checks it (no allocation except the size table of
// structs that have variable arrays).
template <bool kBuild>
class Reader {
 public:
  // base: byte offset of data in the whole message (for error messages).
  Reader(const uint8_t* data, size_t size, size_t base)
      : data_(data), size_(size), base_(base), steps_left_(4 * static_cast<int64_t>(size) + 4096) {}

  bool Struct(const StructDef& def, Value* out, int depth) {
    if (depth > kMaxDepth) return Fail("nesting deeper than " + std::to_string(kMaxDepth));
    if (kBuild) {
      out->kind = Value::Kind::kStruct;
      out->prim = Primitive::kStruct;
      out->type = &def;
      out->items.resize(def.members.size());
    }
    bool has_variable = false;
    for (const Member& m : def.members)
      for (const Dim& d : m.dims) has_variable |= d.variable;
    std::vector<int64_t> ints;  // integer scalars, for variable array sizes
    for (size_t k = 0; k < def.members.size(); ++k) {
      const Member& m = def.members[k];
      Value* slot = kBuild ? &out->items[k] : nullptr;
      if (m.dims.empty() && IsInteger(m.type)) {
        int64_t v = 0;
        if (!Integer(m, &v)) return false;
        if (kBuild) SetInt(slot, m.type, v);
        if (has_variable) {
          if (ints.empty()) ints.resize(def.members.size(), 0);
          ints[k] = v;
        }
        continue;
      }
      if (!Array(def, m, 0, ints, slot, depth)) return false;
    }
    return true;
  }

  size_t pos() const { return pos_; }
  const std::string& error() const { return error_; }

 private:
  bool Fail(const std::string& what) {
    error_ = what + " at byte " + std::to_string(base_ + pos_);
    return false;
  }
  bool Need(size_t n, const Member& m) {
    if (size_ - pos_ >= n) return true;
    return Fail("truncated: " + m.name + " needs " + std::to_string(n) + " byte(s), " +
                std::to_string(size_ - pos_) + " left");
  }
  static void SetInt(Value* v, Primitive p, int64_t x) {
    v->kind = Value::Kind::kInt;
    v->prim = p;
    v->i = x;
  }
  bool Integer(const Member& m, int64_t* v) {
    const int n = PrimitiveSize(m.type);
    if (!Need(n, m)) return false;
    const uint64_t raw = LoadBigEndian(data_ + pos_, n);
    *v = m.type == Primitive::kByte ? static_cast<int64_t>(raw) : SignExtend(raw, n);
    pos_ += n;
    return true;
  }

  // Smallest encoding of one element of m after `dim` dimensions (0 when it can be empty).
  static int64_t MinElement(const Member& m, size_t dim) {
    int64_t elem = m.type == Primitive::kString   ? 5
                   : m.type == Primitive::kStruct ? m.nested->min_encoded_size
                                                  : PrimitiveSize(m.type);
    for (size_t k = dim; k < m.dims.size(); ++k) {
      const Dim& d = m.dims[k];
      if (d.variable) return 0;
      if (d.size != 0 && elem > (int64_t{1} << 40) / d.size) return int64_t{1} << 40;
      elem *= d.size;
    }
    return elem;
  }

  bool Array(const StructDef& def, const Member& m, size_t dim, const std::vector<int64_t>& ints,
             Value* out, int depth) {
    if (dim == m.dims.size()) return Leaf(m, out, depth);
    const Dim& d = m.dims[dim];
    int64_t count = d.size;
    if (d.variable) {
      count = ints.empty() ? 0 : ints[d.size_member];
      if (count < 0)
        return Fail("negative length " + std::to_string(count) + " of " + m.name + " (" +
                    def.members[d.size_member].name + ")");
    }
    const int64_t min = MinElement(m, dim + 1);
    const int64_t left = static_cast<int64_t>(size_ - pos_);
    if (min > 0 && count > left / min)
      return Fail("truncated: " + m.name + " has " + std::to_string(count) +
                  " element(s) of at least " + std::to_string(min) + " byte(s), " +
                  std::to_string(left) + " left");
    steps_left_ -= count;
    if (steps_left_ < 0) return Fail("too many elements for the payload size in " + m.name);
    if (kBuild) {
      out->kind = Value::Kind::kArray;
      out->prim = m.type;
      out->items.resize(static_cast<size_t>(count));
    }
    for (int64_t k = 0; k < count; ++k)
      if (!Array(def, m, dim + 1, ints, kBuild ? &out->items[k] : nullptr, depth)) return false;
    return true;
  }

  bool Leaf(const Member& m, Value* out, int depth) {
    switch (m.type) {
      case Primitive::kStruct:
        return Struct(*m.nested, out, depth + 1);
      case Primitive::kString: {
        if (!Need(4, m)) return false;
        const int64_t len = SignExtend(LoadBigEndian(data_ + pos_, 4), 4);
        if (len < 1) return Fail("bad string length " + std::to_string(len) + " in " + m.name);
        pos_ += 4;
        if (!Need(static_cast<size_t>(len), m)) return false;
        if (data_[pos_ + len - 1] != 0) return Fail("string " + m.name + " is not NUL-terminated");
        if (kBuild) {
          out->kind = Value::Kind::kString;
          out->prim = Primitive::kString;
          out->s.assign(reinterpret_cast<const char*>(data_ + pos_), static_cast<size_t>(len - 1));
        }
        pos_ += len;
        return true;
      }
      case Primitive::kBoolean: {
        if (!Need(1, m)) return false;
        if (kBuild) {
          out->kind = Value::Kind::kBool;
          out->prim = Primitive::kBoolean;
          out->b = data_[pos_] != 0;
        }
        pos_ += 1;
        return true;
      }
      case Primitive::kFloat:
      case Primitive::kDouble: {
        const int n = PrimitiveSize(m.type);
        if (!Need(n, m)) return false;
        const uint64_t raw = LoadBigEndian(data_ + pos_, n);
        if (kBuild) {
          out->kind = Value::Kind::kReal;
          out->prim = m.type;
          if (n == 4) {
            const uint32_t r32 = static_cast<uint32_t>(raw);
            float f;
            std::memcpy(&f, &r32, 4);
            out->d = f;
          } else {
            std::memcpy(&out->d, &raw, 8);
          }
        }
        pos_ += n;
        return true;
      }
      default: {
        int64_t v = 0;
        if (!Integer(m, &v)) return false;
        if (kBuild) SetInt(out, m.type, v);
        return true;
      }
    }
  }

  const uint8_t* data_;
  size_t size_;
  size_t base_;
  size_t pos_ = 0;
  int64_t steps_left_;
  std::string error_;
};

template <bool kBuild>
Decoded DecodeImpl(const TypeRegistry& registry, const void* data, size_t size) {
  Decoded r;
  const auto fp = ReadFingerprint(data, size);
  if (!fp) {
    r.error = "payload of " + std::to_string(size) + " byte(s) is shorter than a fingerprint";
    return r;
  }
  r.fingerprint = *fp;
  r.type = registry.FindByFingerprint(*fp);
  if (!r.type) {
    r.status = DecodeStatus::kUnknownType;
    r.error = "unknown fingerprint " + FingerprintHex(*fp);
    return r;
  }
  Reader<kBuild> reader(static_cast<const uint8_t*>(data) + 8, size - 8, 8);
  if (!reader.Struct(*r.type, kBuild ? &r.value : nullptr, 0)) {
    r.error = reader.error();
    r.value = Value{};
    return r;
  }
  if (reader.pos() != size - 8) {
    r.error = std::to_string(size - 8 - reader.pos()) + " trailing byte(s) after " +
              r.type->full_name;
    r.value = Value{};
    return r;
  }
  r.status = DecodeStatus::kOk;
  return r;
}

class Writer {
 public:
  void Struct(const StructDef& def, const Value& v, const std::string& path) {
    if (v.kind != Value::Kind::kStruct || v.items.size() != def.members.size())
      Fail(path, "expected a " + def.full_name + " with " + std::to_string(def.members.size()) +
                     " member(s)");
    for (size_t k = 0; k < def.members.size(); ++k) {
      const Member& m = def.members[k];
      Array(def, v, m, 0, v.items[k], path.empty() ? m.name : path + "." + m.name);
    }
  }
  std::vector<uint8_t>& bytes() { return out_; }

 private:
  [[noreturn]] static void Fail(const std::string& path, const std::string& what) {
    throw std::invalid_argument("cannot encode " + (path.empty() ? std::string("message") : path) +
                                ": " + what);
  }
  void Put(uint64_t v, int n) {
    for (int k = n - 1; k >= 0; --k) out_.push_back(static_cast<uint8_t>(v >> (8 * k)));
  }
  void Array(const StructDef& def, const Value& parent, const Member& m, size_t dim,
             const Value& v, const std::string& path) {
    if (dim == m.dims.size()) return Leaf(m, v, path);
    const Dim& d = m.dims[dim];
    int64_t count = d.size;
    if (d.variable) {
      const Value& sv = parent.items[d.size_member];
      count = sv.kind == Value::Kind::kInt ? sv.i : -1;
    }
    if (v.kind != Value::Kind::kArray || static_cast<int64_t>(v.items.size()) != count)
      Fail(path, "expected an array of " + std::to_string(count) + " element(s)" +
                     (d.variable ? " (" + def.members[d.size_member].name + ")" : ""));
    for (size_t k = 0; k < v.items.size(); ++k)
      Array(def, parent, m, dim + 1, v.items[k], path + "[" + std::to_string(k) + "]");
  }
  void Leaf(const Member& m, const Value& v, const std::string& path) {
    switch (m.type) {
      case Primitive::kStruct: return Struct(*m.nested, v, path);
      case Primitive::kString:
        if (v.kind != Value::Kind::kString) Fail(path, "expected a string");
        Put(v.s.size() + 1, 4);
        out_.insert(out_.end(), v.s.begin(), v.s.end());
        out_.push_back(0);
        return;
      case Primitive::kBoolean:
        if (v.kind != Value::Kind::kBool) Fail(path, "expected a boolean");
        out_.push_back(v.b ? 1 : 0);
        return;
      case Primitive::kFloat: {
        if (v.kind != Value::Kind::kReal) Fail(path, "expected a number");
        const float f = static_cast<float>(v.d);
        uint32_t raw;
        std::memcpy(&raw, &f, 4);
        Put(raw, 4);
        return;
      }
      case Primitive::kDouble: {
        if (v.kind != Value::Kind::kReal) Fail(path, "expected a number");
        uint64_t raw;
        std::memcpy(&raw, &v.d, 8);
        Put(raw, 8);
        return;
      }
      default:
        if (v.kind != Value::Kind::kInt) Fail(path, "expected an integer");
        Put(static_cast<uint64_t>(v.i), PrimitiveSize(m.type));
        return;
    }
  }
  std::vector<uint8_t> out_;
};

Value DefaultLeaf(const Member& m) {
  Value v;
  v.prim = m.type;
  switch (m.type) {
    case Primitive::kStruct: return MakeDefault(*m.nested);
    case Primitive::kString: v.kind = Value::Kind::kString; break;
    case Primitive::kBoolean: v.kind = Value::Kind::kBool; break;
    case Primitive::kFloat:
    case Primitive::kDouble: v.kind = Value::Kind::kReal; break;
    default: v.kind = Value::Kind::kInt; break;
  }
  return v;
}

Value DefaultArray(const Member& m, size_t dim) {
  if (dim == m.dims.size()) return DefaultLeaf(m);
  Value v;
  v.kind = Value::Kind::kArray;
  v.prim = m.type;
  const int64_t n = m.dims[dim].variable ? 0 : m.dims[dim].size;
  for (int64_t k = 0; k < n; ++k) v.items.push_back(DefaultArray(m, dim + 1));
  return v;
}

template <class V>
V* FindPathImpl(V& root, std::string_view path) {
  V* v = &root;
  size_t pos = 0;
  while (pos < path.size()) {
    if (path[pos] == '[') {
      const size_t close = path.find(']', pos);
      if (close == std::string_view::npos || v->kind != Value::Kind::kArray) return nullptr;
      size_t index = 0;
      const auto [p, ec] = std::from_chars(path.data() + pos + 1, path.data() + close, index);
      if (ec != std::errc() || p != path.data() + close || index >= v->items.size()) return nullptr;
      v = &v->items[index];
      pos = close + 1;
    } else {
      if (path[pos] == '.') ++pos;
      const size_t end = path.find_first_of(".[", pos);
      const std::string_view name = path.substr(pos, end == std::string_view::npos ? end : end - pos);
      if (v->kind != Value::Kind::kStruct) return nullptr;
      const int k = v->type->MemberIndex(name);
      if (k < 0) return nullptr;
      v = &v->items[k];
      pos = end == std::string_view::npos ? path.size() : end;
    }
  }
  return v;
}

}  // namespace

Decoded Decode(const TypeRegistry& registry, const void* data, size_t size) {
  return DecodeImpl<true>(registry, data, size);
}

Decoded Check(const TypeRegistry& registry, const void* data, size_t size) {
  return DecodeImpl<false>(registry, data, size);
}

bool DecodeBody(const StructDef& def, const void* data, size_t size, Value* out,
                std::string* error) {
  Reader<true> reader(static_cast<const uint8_t*>(data), size, 0);
  bool ok = reader.Struct(def, out, 0);
  if (ok && reader.pos() != size) {
    ok = false;
    if (error) *error = std::to_string(size - reader.pos()) + " trailing byte(s)";
  } else if (!ok && error) {
    *error = reader.error();
  }
  return ok;
}

std::vector<uint8_t> Encode(const Value& message) {
  if (message.kind != Value::Kind::kStruct || !message.type)
    throw std::invalid_argument("cannot encode: not a struct value");
  Writer w;
  const uint64_t fp = message.type->fingerprint;
  for (int k = 7; k >= 0; --k) w.bytes().push_back(static_cast<uint8_t>(fp >> (8 * k)));
  w.Struct(*message.type, message, "");
  return std::move(w.bytes());
}

Value MakeDefault(const StructDef& def) {
  Value v;
  v.kind = Value::Kind::kStruct;
  v.prim = Primitive::kStruct;
  v.type = &def;
  for (const Member& m : def.members) v.items.push_back(DefaultArray(m, 0));
  return v;
}

const Value* FindPath(const Value& root, std::string_view path) {
  return FindPathImpl<const Value>(root, path);
}
Value* FindPath(Value& root, std::string_view path) { return FindPathImpl<Value>(root, path); }

std::optional<double> AsNumber(const Value& v) {
  switch (v.kind) {
    case Value::Kind::kInt: return static_cast<double>(v.i);
    case Value::Kind::kReal: return v.d;
    case Value::Kind::kBool: return v.b ? 1.0 : 0.0;
    default: return std::nullopt;
  }
}

namespace {

// The member named `member` and its byte offset in an encoded message, when every member before
// it has a fixed size.
std::optional<std::pair<const Member*, size_t>> LeadingMember(const StructDef& def,
                                                             std::string_view member) {
  size_t offset = 8;
  for (const Member& m : def.members) {
    if (m.name == member) return std::make_pair(&m, offset);
    size_t n = static_cast<size_t>(PrimitiveSize(m.type));  // 0: string or struct
    for (const Dim& d : m.dims) n = d.variable ? 0 : n * static_cast<size_t>(d.size);
    if (n == 0) return std::nullopt;  // a member of variable size comes first
    offset += n;
  }
  return std::nullopt;
}

}  // namespace

std::optional<int64_t> ReadLeadingInteger(const StructDef& def, std::string_view member,
                                          const void* data, size_t size) {
  const auto found = LeadingMember(def, member);
  if (!found) return std::nullopt;
  const auto [m, offset] = *found;
  const int n = PrimitiveSize(m->type);
  if (!IsInteger(m->type) || !m->dims.empty() || size < offset + n) return std::nullopt;
  const uint64_t raw = LoadBigEndian(static_cast<const uint8_t*>(data) + offset, n);
  return m->type == Primitive::kByte ? static_cast<int64_t>(raw) : SignExtend(raw, n);
}

std::optional<std::string> ReadLeadingString(const StructDef& def, std::string_view member,
                                             const void* data, size_t size) {
  const auto found = LeadingMember(def, member);
  if (!found) return std::nullopt;
  const auto [m, offset] = *found;
  if (m->type != Primitive::kString || !m->dims.empty() || size < offset + 4) return std::nullopt;
  const auto* p = static_cast<const uint8_t*>(data) + offset;
  const int64_t len = SignExtend(LoadBigEndian(p, 4), 4);  // with the terminating NUL
  if (len < 1 || static_cast<uint64_t>(len) > size - offset - 4 || p[4 + len - 1] != 0) return std::nullopt;
  return std::string(reinterpret_cast<const char*>(p + 4), static_cast<size_t>(len - 1));
}

std::string FingerprintHex(uint64_t fingerprint) {
  char buf[19];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(fingerprint));
  return buf;
}

std::optional<uint64_t> ReadFingerprint(const void* data, size_t size) {
  if (size < 8 || !data) return std::nullopt;
  return LoadBigEndian(static_cast<const uint8_t*>(data), 8);
}

}  // namespace tp::lcmreflect
