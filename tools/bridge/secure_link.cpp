#include "tools/bridge/secure_link.hpp"

#include <sodium.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "common/runtime/big_endian.hpp"

namespace tp::bridge {
namespace {

constexpr uint8_t kMagic[4] = {'T', 'P', 'S', 'L'};
constexpr uint8_t kVersion = 1;
constexpr uint8_t kTypeHello = 1, kTypeData = 2;
constexpr int kHelloPlainBytes = 8 + 8 + 32 + 32;
constexpr double kMinHelloInterval_s = 0.05;  // answers to HELLOs are rate limited to this
constexpr uint64_t kMaxCounter = uint64_t{1} << 48;  // rekey long before the counter could wrap

void PutU64(uint8_t* p, uint64_t v) { StoreBigEndian(p, v, 8); }
uint64_t GetU64(const uint8_t* p) { return LoadBigEndian(p, 8); }
void PutHeader(uint8_t* out, uint8_t type) {
  std::memcpy(out, kMagic, 4);
  out[4] = kVersion;
  out[5] = type;
  out[6] = out[7] = 0;
}
std::array<uint8_t, 24> CounterNonce(uint64_t counter) {
  std::array<uint8_t, 24> n{};
  PutU64(n.data(), counter);
  return n;
}

}  // namespace

// The ring of 16 words holds the word of top - 1 and the 15 before it: a counter in an older
// word is outside the window (at least 961 and at most 1024 counters below top).
bool SecureLink::ReplayWindow::Fresh(uint64_t counter) const {
  if (counter >= top) return true;
  if ((top - 1) / 64 - counter / 64 >= bits.size()) return false;
  return !(bits[(counter / 64) % bits.size()] >> (counter % 64) & 1);
}

void SecureLink::ReplayWindow::Accept(uint64_t counter) {
  if (counter >= top) {
    // Words after the word of top - 1, up to the counter's, start empty.
    const uint64_t first = top == 0 ? 0 : (top - 1) / 64 + 1, last = counter / 64;
    if (last >= first) {
      if (last - first >= bits.size()) bits.fill(0);
      else for (uint64_t w = first; w <= last; ++w) bits[w % bits.size()] = 0;
    }
    top = counter + 1;
  }
  bits[(counter / 64) % bits.size()] |= uint64_t{1} << (counter % 64);
}

SecureLink::SecureLink(const SiteKeys& mine, const PublicKey& peer, const SecureLinkConfig& config,
                       int64_t epoch_utime, double now_s)
    : config_(config), epoch_utime_(epoch_utime) {
  InitSodium();
  client_ = std::memcmp(mine.public_key.data(), peer.data(), peer.size()) < 0;
  const int rc = client_ ? crypto_kx_client_session_keys(hello_rx_.data(), hello_tx_.data(),
                                                         mine.public_key.data(),
                                                         mine.secret_key.data(), peer.data())
                         : crypto_kx_server_session_keys(hello_rx_.data(), hello_tx_.data(),
                                                         mine.public_key.data(),
                                                         mine.secret_key.data(), peer.data());
  if (rc != 0 || mine.public_key == peer) {
    throw std::runtime_error("the peer's public key is unusable (it must be the other site's key, "
                             "not this site's own)");
  }
  NewEphemeral(now_s);
}

SecureLink::~SecureLink() {
  sodium_memzero(hello_rx_.data(), hello_rx_.size());
  sodium_memzero(hello_tx_.data(), hello_tx_.size());
  sodium_memzero(ephemeral_sk_.data(), ephemeral_sk_.size());
  for (KeySet& k : sets_) {
    sodium_memzero(k.rx.data(), k.rx.size());
    sodium_memzero(k.tx.data(), k.tx.size());
  }
}

void SecureLink::NewEphemeral(double now_s) {
  crypto_kx_keypair(ephemeral_pk_.data(), ephemeral_sk_.data());
  ephemeral_since_s_ = now_s;
  hello_now_ = true;
  if (has_peer_ephemeral_) DeriveKeySet(now_s);
}

int SecureLink::Current() const {
  for (int i = 0; i < static_cast<int>(sets_.size()); ++i) {
    const KeySet& k = sets_[i];
    if (k.used && k.my_ephemeral == ephemeral_pk_ && k.peer_ephemeral == peer_ephemeral_) return i;
  }
  return -1;
}

// The key set of (our ephemeral, the peer's ephemeral); the others open datagrams for a grace time.
void SecureLink::DeriveKeySet(double now_s) {
  if (Current() >= 0) return;
  int slot = -1;  // an unused slot, else the oldest one not in use for sending
  for (int i = 0; i < static_cast<int>(sets_.size()); ++i) {
    if (!sets_[i].used) {
      slot = i;
      break;
    }
    if (i != tx_ && (slot < 0 || sets_[i].created_s < sets_[slot].created_s)) slot = i;
  }
  for (KeySet& k : sets_) {
    if (k.used) k.retire_s = std::min(k.retire_s, now_s + config_.key_grace_s);
  }
  KeySet& k = sets_[slot];
  k = KeySet{};
  const int rc = client_ ? crypto_kx_client_session_keys(k.rx.data(), k.tx.data(), ephemeral_pk_.data(),
                                                         ephemeral_sk_.data(), peer_ephemeral_.data())
                         : crypto_kx_server_session_keys(k.rx.data(), k.tx.data(), ephemeral_pk_.data(),
                                                         ephemeral_sk_.data(), peer_ephemeral_.data());
  if (rc != 0) return;  // a low-order point from an authenticated peer: leave the set unused
  const PublicKey& c = client_ ? ephemeral_pk_ : peer_ephemeral_;
  const PublicKey& s = client_ ? peer_ephemeral_ : ephemeral_pk_;
  crypto_generichash_state h;
  crypto_generichash_init(&h, nullptr, 0, k.id.size());
  crypto_generichash_update(&h, c.data(), c.size());
  crypto_generichash_update(&h, s.data(), s.size());
  crypto_generichash_final(&h, k.id.data(), k.id.size());
  k.used = true;
  k.my_ephemeral = ephemeral_pk_;
  k.peer_ephemeral = peer_ephemeral_;
  k.retire_s = std::numeric_limits<double>::infinity();
  k.created_s = now_s;
}

int SecureLink::Seal(const uint8_t* plain, int size, uint8_t* out, int capacity) {
  if (tx_ < 0) {
    ++c_.unkeyed;
    return 0;
  }
  if (size < 0 || capacity < size + kDataOverhead) return -1;
  KeySet& k = sets_[tx_];
  if (k.tx_counter >= kMaxCounter) {
    ++c_.unkeyed;
    return 0;
  }
  const uint64_t counter = k.tx_counter++;
  PutHeader(out, kTypeData);
  std::memcpy(out + 8, k.id.data(), 8);
  PutU64(out + 16, counter);
  const auto nonce = CounterNonce(counter);
  unsigned long long sealed = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(out + 24, &sealed, plain, static_cast<unsigned long long>(size),
                                             out, 24, nullptr, nonce.data(), k.tx.data());
  ++c_.sealed;
  return 24 + static_cast<int>(sealed);
}

int SecureLink::Hello(double now_s, uint8_t* out, int capacity) {
  if (now_s - ephemeral_since_s_ >= config_.rekey_period_s ||
      (tx_ >= 0 && sets_[tx_].tx_counter >= kMaxCounter)) {
    NewEphemeral(now_s);
    ++c_.rekeys;
  }
  const bool due = now_s >= next_hello_s_ || (hello_now_ && now_s - last_hello_s_ >= kMinHelloInterval_s);
  if (!due || capacity < kHelloBytes) return 0;
  uint8_t plain[kHelloPlainBytes] = {};
  PutU64(plain, static_cast<uint64_t>(epoch_utime_));
  PutU64(plain + 8, ++hello_counter_);
  std::memcpy(plain + 16, ephemeral_pk_.data(), 32);
  if (has_peer_ephemeral_) std::memcpy(plain + 48, peer_ephemeral_.data(), 32);
  PutHeader(out, kTypeHello);
  randombytes_buf(out + 8, 24);
  unsigned long long sealed = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(out + 32, &sealed, plain, sizeof(plain), out, 8, nullptr,
                                             out + 8, hello_tx_.data());
  next_hello_s_ = now_s + config_.hello_period_s;
  last_hello_s_ = now_s;
  hello_now_ = false;
  ++c_.hellos_sent;
  return kHelloBytes;
}

SecureLink::Result SecureLink::Drop(int64_t* counter, const char* reason) {
  ++*counter;
  last_reject_ = reason;
  return Result::kDropped;
}

SecureLink::Result SecureLink::Open(const uint8_t* in, int size, double now_s, uint8_t* plain,
                                    int capacity, int* plain_size) {
  if (size < 8 || std::memcmp(in, kMagic, 4) != 0 || in[4] != kVersion || in[6] != 0 || in[7] != 0) {
    return Drop(&c_.malformed, "not a secure-link datagram (size, magic or version)");
  }
  if (in[5] == kTypeHello) return OpenHello(in, size, now_s);
  if (in[5] == kTypeData) return OpenData(in, size, now_s, plain, capacity, plain_size);
  return Drop(&c_.malformed, "unknown secure-link datagram type");
}

SecureLink::Result SecureLink::OpenHello(const uint8_t* in, int size, double now_s) {
  if (size != kHelloBytes) return Drop(&c_.malformed, "HELLO of the wrong size");
  uint8_t p[kHelloPlainBytes];
  unsigned long long n = 0;
  if (crypto_aead_xchacha20poly1305_ietf_decrypt(p, &n, nullptr, in + 32, kHelloBytes - 32, in, 8, in + 8,
                                                 hello_rx_.data()) != 0 ||
      n != sizeof(p)) {
    return Drop(&c_.auth_failed, "HELLO did not authenticate (not the configured peer's key)");
  }
  const int64_t epoch = static_cast<int64_t>(GetU64(p));
  const uint64_t counter = GetU64(p + 8);
  if (has_peer_hello_ && (epoch < peer_epoch_ || (epoch == peer_epoch_ && counter <= peer_counter_))) {
    return Drop(&c_.stale_hellos, "HELLO not newer than one taken before (replayed, or the peer's "
                                  "clock stepped back at its restart)");
  }
  has_peer_hello_ = true;
  peer_epoch_ = epoch;
  peer_counter_ = counter;
  ++c_.hellos_taken;
  PublicKey eph, seen;
  std::memcpy(eph.data(), p + 16, 32);
  std::memcpy(seen.data(), p + 48, 32);
  if (!has_peer_ephemeral_ || eph != peer_ephemeral_) {
    has_peer_ephemeral_ = true;
    peer_ephemeral_ = eph;
    DeriveKeySet(now_s);
    hello_now_ = true;  // tell the peer we have its new key
  }
  if (seen != ephemeral_pk_) {
    hello_now_ = true;  // the peer does not know our current key yet
    return Result::kHandshake;
  }
  if (Current() >= 0) tx_ = Current();  // the peer holds our current key set: send with it
  return Result::kHandshake;
}

int SecureLink::FindKeySet(const uint8_t* id, double now_s) const {
  for (int i = 0; i < static_cast<int>(sets_.size()); ++i) {
    if (sets_[i].used && sets_[i].retire_s > now_s && std::memcmp(sets_[i].id.data(), id, 8) == 0) return i;
  }
  return -1;
}

SecureLink::Result SecureLink::OpenData(const uint8_t* in, int size, double now_s, uint8_t* plain,
                                        int capacity, int* plain_size) {
  if (size < kDataOverhead || capacity < size - kDataOverhead) {
    return Drop(&c_.malformed, "DATA too short or too large");
  }
  const int i = FindKeySet(in + 8, now_s);
  if (i < 0) return Drop(&c_.unknown_key, "DATA under no current key set (an old session, or forged)");
  KeySet& k = sets_[i];
  const uint64_t counter = GetU64(in + 16);
  if (!k.window.Fresh(counter)) return Drop(&c_.replayed, "DATA counter already seen or too old (replay)");
  const auto nonce = CounterNonce(counter);
  unsigned long long n = 0;
  if (crypto_aead_xchacha20poly1305_ietf_decrypt(plain, &n, nullptr, in + 24,
                                                 static_cast<unsigned long long>(size - 24), in, 24,
                                                 nonce.data(), k.rx.data()) != 0) {
    return Drop(&c_.auth_failed, "DATA did not authenticate (forged or altered)");
  }
  k.window.Accept(counter);
  if (i == Current()) tx_ = i;  // the peer sealed under it, so it holds this key set
  *plain_size = static_cast<int>(n);
  ++c_.opened;
  return Result::kData;
}

}  // namespace tp::bridge
