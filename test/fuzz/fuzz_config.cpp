// The config loader: any text gives either a ConfigNode or a ConfigError, never another exception
// or a crash; reading keys of every kind from it does the same.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    auto c = tp::ConfigNode::LoadString(text, "fuzz.yaml");
    auto attempt = [](auto&& f) {
      try {
        f();
      } catch (const tp::ConfigError&) {
      }
    };
    attempt([&] { c.Get("a", 1.0, tp::Range{0, 10}); });
    attempt([&] { c.Get("b", 1); });
    attempt([&] { c.Get("c", false); });
    attempt([&] { c.Get<std::string>("d", ""); });
    attempt([&] { c.GetList("e", {}, 3); });
    attempt([&] { c.GetChoice("f", "x", {"x", "y"}); });
    attempt([&] { c.Child("g").Get("h", 0.0); });
    attempt([&] { c.Get("g.h.i", 0.0); });
    attempt([&] {
      for (auto& child : c.Children("k")) child.Get("x", 0.0);
    });
    attempt([&] { (void)c.Keys(); });
    attempt([&] { c.CheckAllKeysUsed(); });
  } catch (const tp::ConfigError&) {
  }
  return 0;
}
