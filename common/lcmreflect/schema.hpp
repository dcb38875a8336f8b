#pragma once
// LCM type schemas read from .lcm definitions, with lcm-gen's fingerprints, so that tools can decode
// any project message generically: a new .lcm file needs a rebuild (it is embedded) but no code.
//
// Why a schema-driven decoder and not lcm-gen's C typeinfo (--c-typeinfo): the C decoders malloc
// whatever sizes a payload claims and keep pointers into their own structs, which is the wrong
// shape for a decoder that is fed garbage (fuzzing, foreign traffic). Reading the .lcm files gives
// a pure function over bytes with bounded work, works for types loaded at run time (--types DIR)
// and keeps the field comments (units, frames) for display. The fingerprints are computed with
// lcm-gen's algorithm and tested against the generated C++ and Python code.
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tp::lcmreflect {

// Error in an .lcm definition: "<origin>:<line>: <what>".
struct SchemaError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Primitive : uint8_t {
  kInt8, kInt16, kInt32, kInt64, kByte, kFloat, kDouble, kString, kBoolean, kStruct
};

// The LCM spelling of a primitive ("int8_t", "double", ...; "struct" for kStruct).
const char* PrimitiveName(Primitive p);
// Encoded size in bytes of a fixed-size primitive; 0 for kString and kStruct.
int PrimitiveSize(Primitive p);
bool IsInteger(Primitive p);

struct StructDef;

struct Dim {
  bool variable = false;     // size given by an earlier integer member
  int64_t size = 0;          // constant size (when !variable)
  std::string size_text;     // as written ("7" or "num_objects"); part of the fingerprint
  int size_member = -1;      // index of the member holding the size (when variable)
};

struct Member {
  std::string name;
  Primitive type = Primitive::kDouble;
  std::string type_name;         // fully qualified name for kStruct ("tp.remote_object_t")
  const StructDef* nested = nullptr;  // resolved for kStruct
  std::vector<Dim> dims;         // empty for a scalar
  std::string comment;           // the // comment on the declaration's line, if any
};

struct Constant {
  std::string name;
  Primitive type = Primitive::kInt32;
  std::string value;             // as written
};

struct StructDef {
  std::string package;           // "tp" ("" when none)
  std::string name;              // "haptic_state_t"
  std::string full_name;         // "tp.haptic_state_t"
  std::string origin;            // file it came from
  std::vector<Member> members;
  std::vector<Constant> constants;
  uint64_t base_hash = 0;        // lcm-gen's per-struct hash (members only)
  uint64_t fingerprint = 0;      // the 8 bytes that lead every encoded message
  int64_t min_encoded_size = 0;  // smallest encoding without the fingerprint (empty strings and
                                 // variable arrays); bounds how many elements a payload can hold
  int MemberIndex(std::string_view name) const;  // -1 when absent
};

// One .lcm text and where it came from (for error messages).
struct LcmSource {
  std::string origin;
  std::string text;
};

// An immutable set of resolved types, found by fingerprint or name. Thread-safe to read.
class TypeRegistry {
 public:
  // Parses every source, resolves nested types and computes fingerprints. Throws SchemaError
  // (file, line, what) on syntax errors, unknown types, bad array sizes or duplicate names.
  static TypeRegistry FromSources(const std::vector<LcmSource>& sources);
  // The project's own types (lcmtypes/*.lcm, embedded at build time).
  static const TypeRegistry& Builtin();
  // The project's types plus every *.lcm file found in `dirs` (each a folder or a file).
  static TypeRegistry BuiltinPlus(const std::vector<std::string>& dirs);
  // The embedded sources of Builtin().
  static const std::vector<LcmSource>& BuiltinSources();

  const StructDef* FindByFingerprint(uint64_t fingerprint) const;
  // Full ("tp.wrench_t") or short ("wrench_t") name; nullptr when absent or ambiguous.
  const StructDef* FindByName(std::string_view name) const;
  const std::vector<std::unique_ptr<StructDef>>& types() const { return types_; }

  TypeRegistry(TypeRegistry&&) = default;
  TypeRegistry& operator=(TypeRegistry&&) = default;

 private:
  TypeRegistry() = default;
  std::vector<std::unique_ptr<StructDef>> types_;
  std::map<uint64_t, const StructDef*> by_fingerprint_;
  std::map<std::string, const StructDef*, std::less<>> by_name_;
};

// Parses one .lcm text into unresolved structs (nested types named but not linked, no hashes).
// Exposed for tests; TypeRegistry::FromSources is the normal entry point.
std::vector<StructDef> ParseLcm(std::string_view text, const std::string& origin);

// lcm-gen's hash of one struct's members (names, primitive types, dimensions), before nesting.
uint64_t StructBaseHash(const StructDef& def);

}  // namespace tp::lcmreflect
