#pragma once
// Generic LCM values: decode any registered type from bytes, encode it back, find fields by path.
// Decode is a pure function over bytes with bounded work (O(payload size) steps and memory, nesting
// depth capped); truncated or garbage payloads give an error, never a crash.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/lcmreflect/schema.hpp"

namespace tp::lcmreflect {

// A decoded value. Leaves keep their LCM primitive (to print floats as floats, bytes as bytes).
struct Value {
  enum class Kind : uint8_t { kInt, kReal, kBool, kString, kStruct, kArray };
  Kind kind = Kind::kInt;
  Primitive prim = Primitive::kInt64;  // leaf type (kStruct for structs and arrays of structs)
  int64_t i = 0;                       // kInt
  double d = 0;                        // kReal
  bool b = false;                      // kBool
  std::string s;                       // kString
  const StructDef* type = nullptr;     // kStruct
  std::vector<Value> items;            // kStruct: one per member, in declaration order; kArray
};

enum class DecodeStatus { kOk, kUnknownType, kError };

struct Decoded {
  DecodeStatus status = DecodeStatus::kError;
  uint64_t fingerprint = 0;          // first 8 bytes (0 when the payload is shorter)
  const StructDef* type = nullptr;   // set for kOk and for kError of a known fingerprint
  Value value;                       // the message (kOk only)
  std::string error;                 // what went wrong, with the byte offset (kError only)
  bool ok() const { return status == DecodeStatus::kOk; }
};

// Decodes a whole message (fingerprint + body) with the registry's types. The payload must be
// consumed exactly (trailing bytes are an error, as in the generated decoders).
Decoded Decode(const TypeRegistry& registry, const void* data, size_t size);
// Like Decode but builds no value: status, type and error only (cheap enough for every message).
Decoded Check(const TypeRegistry& registry, const void* data, size_t size);
// Decodes a body without fingerprint as type `def`. Returns false and sets *error on failure.
bool DecodeBody(const StructDef& def, const void* data, size_t size, Value* out, std::string* error);

// Encodes a struct value (from Decode, or built with MakeDefault) with its fingerprint.
// Throws std::invalid_argument naming the path when the value does not match its type (kind,
// member count, array length vs. its size member or constant size).
std::vector<uint8_t> Encode(const Value& message);

// A value of type `def` with zero numbers, empty strings, variable arrays of length 0.
Value MakeDefault(const StructDef& def);

// The value at `path` ("seq", "q[3]", "objects[1].name", "m[0][2]"); nullptr when absent.
const Value* FindPath(const Value& root, std::string_view path);
Value* FindPath(Value& root, std::string_view path);

// The leaf as a double (ints, reals, booleans); nullopt for strings, structs and arrays.
std::optional<double> AsNumber(const Value& v);

// Reads integer member `member` straight from an encoded message of type `def`, without decoding,
// when every member before it has a fixed size (true for utime and seq of every project type).
// nullopt when the member is absent, not an integer scalar, behind a variable-size member, or the
// payload is too short.
std::optional<int64_t> ReadLeadingInteger(const StructDef& def, std::string_view member,
                                          const void* data, size_t size);

// Reads string member `member` the same way (LCM strings: int32 length with the NUL, bytes, NUL).
// nullopt when absent, not a string scalar, behind a variable-size member, or malformed.
std::optional<std::string> ReadLeadingString(const StructDef& def, std::string_view member,
                                             const void* data, size_t size);

// "0x0123456789abcdef"
std::string FingerprintHex(uint64_t fingerprint);
// The fingerprint of an encoded message (its first 8 bytes, big-endian); nullopt when shorter.
std::optional<uint64_t> ReadFingerprint(const void* data, size_t size);

}  // namespace tp::lcmreflect
