// bench_bridge: what the authenticated link adds per datagram. A bridge datagram the size of a
// HAPTIC_<S>_STATE message is encoded (plain framing), then sealed by one SecureLink and opened
// by its peer (XChaCha20-Poly1305, replay window), beside the plain encode + decode alone.
#include <benchmark/benchmark.h>

#include <vector>

#include "tools/bridge/datagram.hpp"
#include "tools/bridge/secure_link.hpp"
#include "tools/bridge/test/secure_link_handshake.hpp"

namespace tp::bridge {
namespace {

constexpr int kPayload = 420;  // about a haptic_state_t

std::vector<uint8_t> Datagram() {
  std::vector<uint8_t> payload(kPayload, 0x5a), out(kHeaderBytes + 64 + kPayload);
  DatagramHeader h;
  h.sender_id = 1;
  const int n = EncodeDatagram(h, "HAPTIC_LEFT_STATE", payload.data(), kPayload, out.data(),
                               static_cast<int>(out.size()));
  out.resize(static_cast<size_t>(n));
  return out;
}

void PlainEncodeDecode(benchmark::State& state) {
  std::vector<uint8_t> payload(kPayload, 0x5a), out(kHeaderBytes + 64 + kPayload);
  DatagramHeader h;
  for (auto _ : state) {
    ++h.link_seq;
    const int n = EncodeDatagram(h, "HAPTIC_LEFT_STATE", payload.data(), kPayload, out.data(),
                                 static_cast<int>(out.size()));
    DatagramView v;
    benchmark::DoNotOptimize(DecodeDatagram(out.data(), n, &v));
  }
}
BENCHMARK(PlainEncodeDecode);

void SealAndOpen(benchmark::State& state) {
  const SiteKeys ka = GenerateSiteKeys(), kb = GenerateSiteKeys();
  SecureLink a(ka, kb.public_key, {}, 1, 0), b(kb, ka.public_key, {}, 2, 0);
  Handshake(a, b, 0.0);
  std::vector<uint8_t> p(8192);
  int n = 0;
  const std::vector<uint8_t> d = Datagram();
  std::vector<uint8_t> sealed(d.size() + SecureLink::kDataOverhead);
  for (auto _ : state) {
    const int s = a.Seal(d.data(), static_cast<int>(d.size()), sealed.data(), static_cast<int>(sealed.size()));
    if (b.Open(sealed.data(), s, 1.0, p.data(), static_cast<int>(p.size()), &n) != SecureLink::Result::kData) {
      state.SkipWithError("did not open");
    }
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(d.size()));
}
BENCHMARK(SealAndOpen);

}  // namespace
}  // namespace tp::bridge

BENCHMARK_MAIN();
