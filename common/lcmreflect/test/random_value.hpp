#pragma once
// Test helper: a random value of any registered type, from a seeded generator. Variable arrays get
// 0..max_length elements and their size members are set to match; nesting deeper than max_depth
// gets empty variable arrays (so recursive types terminate).
#include <random>
#include <string>

#include "common/lcmreflect/value.hpp"

namespace tp::lcmreflect::testing {

inline Value RandomValue(const StructDef& def, std::mt19937_64& rng, int max_length = 3,
                         int depth = 0, int max_depth = 3);

inline Value RandomLeaf(const Member& m, std::mt19937_64& rng, int max_length, int depth,
                        int max_depth) {
  Value v;
  v.prim = m.type;
  switch (m.type) {
    case Primitive::kStruct: return RandomValue(*m.nested, rng, max_length, depth + 1, max_depth);
    case Primitive::kString: {
      v.kind = Value::Kind::kString;
      const int n = static_cast<int>(rng() % 12);
      for (int k = 0; k < n; ++k) v.s += static_cast<char>('a' + rng() % 26);
      if (rng() % 4 == 0) v.s += ", \"quoted\"";
      return v;
    }
    case Primitive::kBoolean:
      v.kind = Value::Kind::kBool;
      v.b = rng() % 2;
      return v;
    case Primitive::kFloat:
      v.kind = Value::Kind::kReal;
      v.d = static_cast<float>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
      return v;
    case Primitive::kDouble:
      v.kind = Value::Kind::kReal;
      v.d = std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
      return v;
    default: {
      v.kind = Value::Kind::kInt;
      const int bits = 8 * PrimitiveSize(m.type);
      const uint64_t raw = rng();
      v.i = m.type == Primitive::kByte ? static_cast<int64_t>(raw & 0xff)
            : bits == 64               ? static_cast<int64_t>(raw)
                         : static_cast<int64_t>(raw << (64 - bits)) >> (64 - bits);
      return v;
    }
  }
}

inline Value RandomArray(const Value& parent, const Member& m, size_t dim, std::mt19937_64& rng,
                         int max_length, int depth, int max_depth) {
  if (dim == m.dims.size()) return RandomLeaf(m, rng, max_length, depth, max_depth);
  const Dim& d = m.dims[dim];
  const int64_t n = d.variable ? parent.items[d.size_member].i : d.size;
  Value v;
  v.kind = Value::Kind::kArray;
  v.prim = m.type;
  for (int64_t k = 0; k < n; ++k)
    v.items.push_back(RandomArray(parent, m, dim + 1, rng, max_length, depth, max_depth));
  return v;
}

inline Value RandomValue(const StructDef& def, std::mt19937_64& rng, int max_length, int depth,
                         int max_depth) {
  Value v;
  v.kind = Value::Kind::kStruct;
  v.prim = Primitive::kStruct;
  v.type = &def;
  v.items.resize(def.members.size());
  // Integer scalars first: the ones that size arrays get a small length.
  std::vector<bool> is_size(def.members.size(), false);
  for (const Member& m : def.members)
    for (const Dim& d : m.dims)
      if (d.variable) is_size[d.size_member] = true;
  for (size_t k = 0; k < def.members.size(); ++k) {
    const Member& m = def.members[k];
    if (!m.dims.empty() || !IsInteger(m.type)) continue;
    v.items[k] = RandomLeaf(m, rng, max_length, depth, max_depth);
    if (is_size[k]) v.items[k].i = depth >= max_depth ? 0 : static_cast<int64_t>(rng() % (max_length + 1));
  }
  for (size_t k = 0; k < def.members.size(); ++k) {
    const Member& m = def.members[k];
    if (m.dims.empty() && IsInteger(m.type)) continue;
    v.items[k] = RandomArray(v, m, 0, rng, max_length, depth, max_depth);
  }
  return v;
}

}  // namespace tp::lcmreflect::testing
