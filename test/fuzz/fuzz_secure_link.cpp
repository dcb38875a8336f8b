// The bridge's authenticated datagram layer (its first contact with bytes from another network).
// Two links with fixed keys complete a handshake once; then every input is (1) opened as if it came
// from the network: it must be dropped or handshake, never open as data (no input can forge a
// sealed datagram), and (2) sealed by one side and opened by the other: the same bytes come out.
#include <sodium.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "tools/bridge/secure_link.hpp"
#include "tools/bridge/test/secure_link_handshake.hpp"

namespace {

using tp::bridge::SecureLink;

tp::bridge::SiteKeys SeededKeys(uint8_t seed) {
  tp::bridge::InitSodium();
  uint8_t s[crypto_kx_SEEDBYTES];
  std::memset(s, seed, sizeof(s));
  tp::bridge::SiteKeys k;
  crypto_kx_seed_keypair(k.public_key.data(), k.secret_key.data(), s);
  return k;
}

struct Pair {
  Pair() {
    const auto ka = SeededKeys(1), kb = SeededKeys(2);
    a = std::make_unique<SecureLink>(ka, kb.public_key, tp::bridge::SecureLinkConfig{}, 1, 0.0);
    b = std::make_unique<SecureLink>(kb, ka.public_key, tp::bridge::SecureLinkConfig{}, 2, 0.0);
    tp::bridge::Handshake(*a, *b, 0.0);
    if (!a->established() || !b->established()) std::abort();
  }
  std::unique_ptr<SecureLink> a, b;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Pair pair;
  if (size > 70000) return 0;
  std::vector<uint8_t> plain(size + 1), sealed(size + SecureLink::kDataOverhead);
  int n = -1;
  if (pair.b->Open(data, static_cast<int>(size), 1.0, plain.data(), static_cast<int>(plain.size()), &n) ==
      SecureLink::Result::kData) {
    std::abort();  // an input the fuzzer made up opened as data
  }
  const int s = pair.a->Seal(data, static_cast<int>(size), sealed.data(), static_cast<int>(sealed.size()));
  if (s != static_cast<int>(size) + SecureLink::kDataOverhead) std::abort();
  if (pair.b->Open(sealed.data(), s, 1.0, plain.data(), static_cast<int>(plain.size()), &n) !=
          SecureLink::Result::kData ||
      n != static_cast<int>(size) || std::memcmp(plain.data(), data, size) != 0) {
    std::abort();
  }
  return 0;
}
