#pragma once
// A site's static key pair for the authenticated bridge link (libsodium crypto_kx: X25519).
//
// The private key file holds two lines, "secret <64 hex>" and "public <64 hex>", and must be
// readable by its owner only (mode 0600 or stricter): LoadSiteKeys refuses it otherwise. The public
// key is what the other site puts into its bridge config (`security.peer_public_key`).
#include <array>
#include <cstdint>
#include <string>

namespace tp::bridge {

using PublicKey = std::array<uint8_t, 32>;
using SecretKey = std::array<uint8_t, 32>;

struct SiteKeys {
  PublicKey public_key{};
  SecretKey secret_key{};
};

// Initialises libsodium once; throws std::runtime_error if it cannot.
void InitSodium();

// A fresh random key pair.
SiteKeys GenerateSiteKeys();

// Writes the private key file at `path` (created with mode 0600; refuses to overwrite an existing
// file) and `path`.pub with the public key's hex. Throws std::runtime_error naming the path.
void WriteSiteKeys(const SiteKeys& keys, const std::string& path);

// Reads a private key file. Throws std::runtime_error naming the path and the fix when it is
// missing, readable by group or others, malformed, or its public key does not match its secret.
SiteKeys LoadSiteKeys(const std::string& path);

// 64 hex digits -> key; throws std::invalid_argument naming `what` when malformed.
PublicKey ParsePublicKey(const std::string& hex, const std::string& what);
std::string KeyToHex(const PublicKey& key);

}  // namespace tp::bridge
