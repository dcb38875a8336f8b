#include "tools/bridge/site_keys.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tp::bridge {

void InitSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialise");
}

SiteKeys GenerateSiteKeys() {
  InitSodium();
  SiteKeys k;
  crypto_kx_keypair(k.public_key.data(), k.secret_key.data());
  return k;
}

std::string KeyToHex(const PublicKey& key) {
  char hex[2 * 32 + 1];
  sodium_bin2hex(hex, sizeof(hex), key.data(), key.size());
  return hex;
}

PublicKey ParsePublicKey(const std::string& hex, const std::string& what) {
  PublicKey key{};
  size_t n = 0;
  const char* end = nullptr;
  if (hex.size() != 64 ||
      sodium_hex2bin(key.data(), key.size(), hex.data(), hex.size(), nullptr, &n, &end) != 0 ||
      n != key.size() || end != hex.data() + hex.size()) {
    throw std::invalid_argument(what + ": '" + hex +
                                "' is not a key (64 hex digits, as `tools/tp keys` prints it)");
  }
  return key;
}

void WriteSiteKeys(const SiteKeys& keys, const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw std::runtime_error("cannot create key file " + path + ": " + std::strerror(errno) +
                             (errno == EEXIST ? " (remove it first to make a new key pair)" : ""));
  }
  char secret_hex[2 * 32 + 1];
  sodium_bin2hex(secret_hex, sizeof(secret_hex), keys.secret_key.data(), keys.secret_key.size());
  const std::string text = "secret " + std::string(secret_hex) + "\npublic " +
                           KeyToHex(keys.public_key) + "\n";
  sodium_memzero(secret_hex, sizeof(secret_hex));
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!ok || !closed) throw std::runtime_error("cannot write key file " + path + ": " + std::strerror(errno));
  std::ofstream pub(path + ".pub");
  pub << KeyToHex(keys.public_key) << "\n";
  pub.close();
  if (!pub) throw std::runtime_error("cannot write " + path + ".pub");
}

SiteKeys LoadSiteKeys(const std::string& path) {
  InitSodium();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw std::runtime_error("key file " + path + ": " + std::strerror(errno) +
                             " (make one with `tools/tp keys --out " + path + "`)");
  }
  if ((st.st_mode & 077) != 0) {
    std::ostringstream mode;
    mode << std::oct << (st.st_mode & 0777);
    throw std::runtime_error("key file " + path + " is readable by group or others (mode " +
                             mode.str() + "): run `chmod 600 " + path + "`");
  }
  std::ifstream in(path);
  std::string word, secret_hex, public_hex;
  while (in >> word) {
    if (word == "secret") in >> secret_hex;
    else if (word == "public") in >> public_hex;
    else throw std::runtime_error("key file " + path + ": unexpected '" + word + "'");
  }
  SiteKeys k;
  try {
    const PublicKey s = ParsePublicKey(secret_hex, "key file " + path + ", secret");
    std::copy(s.begin(), s.end(), k.secret_key.begin());
    k.public_key = ParsePublicKey(public_hex, "key file " + path + ", public");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  sodium_memzero(secret_hex.data(), secret_hex.size());
  PublicKey derived{};
  crypto_scalarmult_base(derived.data(), k.secret_key.data());
  if (derived != k.public_key) {
    throw std::runtime_error("key file " + path + ": the public key does not belong to the secret key");
  }
  return k;
}

}  // namespace tp::bridge
