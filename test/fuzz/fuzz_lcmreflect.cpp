// The schema-driven decoder behind tp-spy, tp-log info/export and tp-report: any bytes decode to a
// value of a known type, to "unknown type" or to an error, with bounded work; a decoded value
// formats as JSON and text without a crash.
#include <cstdint>
#include <cstdlib>

#include "common/lcmreflect/format.hpp"
#include "common/lcmreflect/schema.hpp"
#include "common/lcmreflect/value.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 20) return 0;
  const tp::lcmreflect::TypeRegistry& types = tp::lcmreflect::TypeRegistry::Builtin();
  const tp::lcmreflect::Decoded d = tp::lcmreflect::Decode(types, data, size);
  if (!d.ok()) return 0;
  const std::string json = tp::lcmreflect::ToJson(d.value);
  const std::string text = tp::lcmreflect::ToText(d.value);
  size_t leaves = 0;
  tp::lcmreflect::Flatten(d.value, [&](const std::string&, const tp::lcmreflect::Value&) { ++leaves; });
  if (json.empty() || (text.empty() && leaves > 0)) std::abort();
  return 0;
}
