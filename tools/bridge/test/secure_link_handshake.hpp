#pragma once
// Test support (unit tests, the fuzz target, the benchmark): two SecureLinks exchange HELLOs in
// memory until both can send, at most four rounds of 0.1 s from t0_s.
#include <utility>
#include <vector>

#include "tools/bridge/secure_link.hpp"

namespace tp::bridge {

inline void Handshake(SecureLink& a, SecureLink& b, double t0_s) {
  std::vector<uint8_t> hello(SecureLink::kHelloBytes), scratch(SecureLink::kHelloBytes);
  int n = 0;
  for (int i = 0; i < 4 && !(a.established() && b.established()); ++i) {
    const double t = t0_s + 0.1 * i;
    for (auto [from, to] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
      const int k = from->Hello(t, hello.data(), static_cast<int>(hello.size()));
      if (k > 0) to->Open(hello.data(), k, t, scratch.data(), static_cast<int>(scratch.size()), &n);
    }
  }
}

}  // namespace tp::bridge
