#pragma once
// The authenticated, encrypted link between two bridges, built from libsodium's reviewed
// constructions only (no primitive of our own):
//   - each site has a static X25519 key pair (crypto_kx) and knows the other's public key;
//   - each bridge start and every rekey period makes a fresh ephemeral crypto_kx key pair and
//     announces it in a HELLO sealed with the static session keys (XChaCha20-Poly1305-IETF, random
//     24-byte nonce), so only the holder of the peer's static secret key can announce one;
//   - the data keys come from crypto_kx over both ephemeral keys: new on every start of either side
//     and every rekey (forward secrecy; a datagram of an earlier session opens under no key of a
//     later one);
//   - every bridge datagram is sealed with XChaCha20-Poly1305-IETF under the data key of its
//     direction; the nonce is the key set's 64-bit counter, carried in the clear and authenticated,
//     and checked against a sliding replay window of 1024 counters (as IPsec's and WireGuard's).
// Roles: the site with the smaller static public key (bytewise) is crypto_kx's "client".
// Directions have their own keys, so a datagram reflected back to its sender never opens.
//
// Wire format (integers big-endian):
//   0  4  magic "TPSL"        4 1 version (1)     5 1 type: 1 HELLO, 2 DATA     6 2 zero
//   HELLO: 8 24 nonce | 32 .. sealed {epoch_utime i64, counter u64, ephemeral pk 32, seen pk 32} + tag
//   DATA:  8  8 key id | 16 8 counter | 24 .. sealed bridge datagram + tag (16)
// The bytes before the sealed part are the AEAD's associated data.
//
// A HELLO is taken only if (epoch_utime, counter) is newer than every HELLO taken before from the
// peer: a replayed HELLO changes nothing. `seen` is the receiver's ephemeral key as the sender
// knows it; a key set is used for sending once the peer has shown it knows it (it echoed our
// ephemeral key, or a datagram opened under it). Nothing changes in the link's state before a
// datagram has been authenticated. Not thread-safe: one thread seals, opens and says hello.
#include <array>
#include <cstdint>

#include "tools/bridge/site_keys.hpp"

namespace tp::bridge {

struct SecureLinkConfig {
  double hello_period_s = 1.0;   // HELLO period (keys announced, and a restarted peer resyncs)
  double rekey_period_s = 300;   // a new ephemeral key pair this often
  double key_grace_s = 5.0;      // a replaced key set still opens datagrams this long
};

struct SecureLinkCounters {
  int64_t sealed = 0, opened = 0, hellos_sent = 0, hellos_taken = 0, rekeys = 0;
  int64_t unkeyed = 0;        // datagrams not sent: no key set the peer knows yet
  int64_t malformed = 0;      // not a secure-link datagram (size, magic, version, type)
  int64_t auth_failed = 0;    // did not authenticate (wrong key, forged, altered)
  int64_t unknown_key = 0;    // DATA under a key id of no current key set
  int64_t replayed = 0;       // DATA whose counter was seen or is older than the window
  int64_t stale_hellos = 0;   // authentic HELLO, but not newer than one taken before (replay)
  // Every datagram from the network that was dropped.
  int64_t dropped() const { return malformed + auth_failed + unknown_key + replayed + stale_hellos; }
};

class SecureLink {
 public:
  static constexpr int kDataOverhead = 24 + 16;  // header + tag
  static constexpr int kHelloBytes = 8 + 24 + 80 + 16;

  // `epoch_utime`: this bridge's start (wall clock, us); a restarted bridge must have a later one.
  SecureLink(const SiteKeys& mine, const PublicKey& peer, const SecureLinkConfig& config,
             int64_t epoch_utime, double now_s);
  ~SecureLink();
  SecureLink(const SecureLink&) = delete;
  SecureLink& operator=(const SecureLink&) = delete;

  // Seals `plain` into out[0, capacity). Returns the sealed size; 0 when no key set is known to
  // the peer yet (counted as unkeyed); -1 when it does not fit.
  int Seal(const uint8_t* plain, int size, uint8_t* out, int capacity);
  // Writes a HELLO into out (capacity >= kHelloBytes) when one is due; returns its size or 0.
  int Hello(double now_s, uint8_t* out, int capacity);

  enum class Result { kData, kHandshake, kDropped };
  // Authenticates a datagram from the network. kData: the bridge datagram is in plain[0,
  // *plain_size) (capacity >= size). kDropped: counted; the link's state is unchanged.
  Result Open(const uint8_t* in, int size, double now_s, uint8_t* plain, int capacity,
              int* plain_size);

  // A key set the peer knows is in use for sending (tx_: the newest one the peer has shown it
  // holds, by echoing our ephemeral key or by sealing a datagram under it).
  bool established() const { return tx_ >= 0; }
  const SecureLinkCounters& counters() const { return c_; }
  const char* last_reject() const { return last_reject_; }

 private:
  using Key = std::array<uint8_t, 32>;
  struct ReplayWindow {
    static constexpr uint64_t kBits = 1024;
    uint64_t top = 0;  // highest counter accepted + 1 (0: none yet)
    std::array<uint64_t, kBits / 64> bits{};
    bool Fresh(uint64_t counter) const;
    void Accept(uint64_t counter);
  };
  struct KeySet {
    bool used = false;
    std::array<uint8_t, 8> id{};
    Key rx{}, tx{};
    PublicKey my_ephemeral{}, peer_ephemeral{};
    uint64_t tx_counter = 0;
    ReplayWindow window;
    double retire_s = 0;     // opens datagrams until then
    double created_s = 0;
  };

  Result OpenHello(const uint8_t* in, int size, double now_s);
  Result OpenData(const uint8_t* in, int size, double now_s, uint8_t* plain, int capacity,
                  int* plain_size);
  void NewEphemeral(double now_s);
  void DeriveKeySet(double now_s);
  int Current() const;  // the key set of both current ephemeral keys, -1 if none
  int FindKeySet(const uint8_t* id, double now_s) const;
  Result Drop(int64_t* counter, const char* reason);

  SecureLinkConfig config_;
  bool client_ = false;
  Key hello_rx_{}, hello_tx_{};
  PublicKey ephemeral_pk_{};
  Key ephemeral_sk_{};
  double ephemeral_since_s_ = 0;
  int64_t epoch_utime_;
  uint64_t hello_counter_ = 0;
  double next_hello_s_ = 0;
  bool hello_now_ = true;
  double last_hello_s_ = -1e300;

  bool has_peer_ephemeral_ = false;
  PublicKey peer_ephemeral_{};
  bool has_peer_hello_ = false;
  int64_t peer_epoch_ = 0;
  uint64_t peer_counter_ = 0;

  std::array<KeySet, 4> sets_{};
  int tx_ = -1;
  SecureLinkCounters c_;
  const char* last_reject_ = "";
};

}  // namespace tp::bridge
