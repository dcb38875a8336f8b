// The authenticated link between two bridges, driven in memory: handshake, data both ways, and
// what an attacker on the network can try (forge, alter, replay, reflect, replay an old session).
#include "tools/bridge/secure_link.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "tools/bridge/test/secure_link_handshake.hpp"

namespace tp::bridge {
namespace {

using Bytes = std::vector<uint8_t>;

struct Site {
  Site(const SiteKeys& mine, const PublicKey& peer, int64_t epoch, double now, SecureLinkConfig c = {})
      : link(mine, peer, c, epoch, now) {}
  SecureLink link;
  Bytes Hello(double now) {
    Bytes out(SecureLink::kHelloBytes);
    out.resize(static_cast<size_t>(link.Hello(now, out.data(), static_cast<int>(out.size()))));
    return out;
  }
  Bytes Seal(const std::string& text) {
    Bytes out(text.size() + SecureLink::kDataOverhead);
    const int n = link.Seal(reinterpret_cast<const uint8_t*>(text.data()), static_cast<int>(text.size()),
                            out.data(), static_cast<int>(out.size()));
    out.resize(n > 0 ? static_cast<size_t>(n) : 0);
    return out;
  }
  // The opened text, or "<dropped>" / "<handshake>".
  std::string Open(const Bytes& d, double now) {
    Bytes plain(d.size() + 1);
    int n = 0;
    switch (link.Open(d.data(), static_cast<int>(d.size()), now, plain.data(), static_cast<int>(plain.size()), &n)) {
      case SecureLink::Result::kData: return std::string(plain.begin(), plain.begin() + n);
      case SecureLink::Result::kHandshake: return "<handshake>";
      case SecureLink::Result::kDropped: return "<dropped>";
    }
    return "";
  }
};

void Handshake(Site& a, Site& b, double now) { tp::bridge::Handshake(a.link, b.link, now); }

class SecureLinkTest : public ::testing::Test {
 protected:
  SiteKeys ka = GenerateSiteKeys(), kb = GenerateSiteKeys(), kx = GenerateSiteKeys();
};

TEST_F(SecureLinkTest, AfterTheHandshakeDataOpensBothWaysAndNothingIsSentBefore) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  EXPECT_TRUE(a.Seal("early").empty()) << "no session key yet: nothing may leave unsealed";
  EXPECT_EQ(a.link.counters().unkeyed, 1);
  Handshake(a, b, 0);
  ASSERT_TRUE(a.link.established());
  ASSERT_TRUE(b.link.established());
  const Bytes d = a.Seal("HAPTIC_LEFT_STATE payload");
  ASSERT_FALSE(d.empty());
  // Encrypted: the plaintext does not appear in the datagram.
  EXPECT_EQ(std::search(d.begin(), d.end(), std::begin("HAPTIC"), std::end("HAPTIC") - 1), d.end());
  EXPECT_EQ(b.Open(d, 0.5), "HAPTIC_LEFT_STATE payload");
  EXPECT_EQ(a.Open(b.Seal("wrench"), 0.5), "wrench");
}

TEST_F(SecureLinkTest, AnotherKeyForgesNothingAndChangesNothing) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  Handshake(a, b, 0);
  // The attacker knows both public keys and has a key pair of its own; it pretends to be A.
  Site x(kx, kb.public_key, 5000, 0);
  const Bytes forged_hello = x.Hello(0.2);
  EXPECT_EQ(b.Open(forged_hello, 0.2), "<dropped>");
  EXPECT_EQ(b.link.counters().auth_failed, 1);
  // A DATA datagram with A's key id, a far-ahead counter and a made-up tag.
  Bytes forged = a.Seal("genuine");
  forged[16] = 0x7f;  // counter byte: far ahead of the window
  EXPECT_EQ(b.Open(forged, 0.3), "<dropped>");
  EXPECT_EQ(b.link.counters().auth_failed, 2);
  // Genuine traffic still opens (the forged counter moved no window, no key was replaced).
  EXPECT_EQ(b.Open(a.Seal("still here"), 0.4), "still here");
}

TEST_F(SecureLinkTest, EveryAlteredByteIsRejected) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  Handshake(a, b, 0);
  const Bytes d = a.Seal("a hand target");
  for (size_t i = 0; i < d.size(); ++i) {
    Bytes bad = d;
    bad[i] ^= 0x01;
    EXPECT_EQ(b.Open(bad, 0.5), "<dropped>") << "byte " << i;
  }
  EXPECT_EQ(b.Open(d, 0.5), "a hand target");
}

TEST_F(SecureLinkTest, ReplaysAreDroppedReorderingWithinTheWindowIsNot) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  Handshake(a, b, 0);
  std::vector<Bytes> sent;
  for (int i = 0; i < 1100; ++i) sent.push_back(a.Seal("m" + std::to_string(i)));
  EXPECT_EQ(b.Open(sent[5], 1), "m5");
  EXPECT_EQ(b.Open(sent[5], 1), "<dropped>");
  EXPECT_EQ(b.Open(sent[3], 1), "m3") << "late but new: accepted once";
  EXPECT_EQ(b.Open(sent[3], 1), "<dropped>");
  EXPECT_EQ(b.Open(sent[1099], 1), "m1099");
  EXPECT_EQ(b.Open(sent[4], 1), "<dropped>") << "older than the window";
  EXPECT_EQ(b.Open(sent[1000], 1), "m1000") << "within the window";
  EXPECT_EQ(b.link.counters().replayed, 3);
}

TEST_F(SecureLinkTest, AReflectedDatagramDoesNotOpenAtItsSender) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  Handshake(a, b, 0);
  EXPECT_EQ(a.Open(a.Seal("to b"), 0.5), "<dropped>");
  EXPECT_EQ(a.Open(a.Hello(3.0), 3.0), "<dropped>");
}

TEST_F(SecureLinkTest, AReplayedOldHelloChangesNoKey) {
  Site a(ka, kb.public_key, 1000, 0), b(kb, ka.public_key, 2000, 0);
  const Bytes first_hello = a.Hello(0);
  Handshake(a, b, 0);
  EXPECT_EQ(b.Open(first_hello, 1), "<dropped>");
  EXPECT_EQ(b.link.counters().stale_hellos, 1);
  EXPECT_EQ(b.Open(a.Seal("after"), 1), "after");
}

TEST_F(SecureLinkTest, AfterARestartTheOldSessionsDatagramsOpenUnderNoKey) {
  Site a(ka, kb.public_key, 1000, 0);
  auto b = std::make_unique<Site>(kb, ka.public_key, 2000, 0);
  Handshake(a, *b, 0);
  const Bytes old_from_a = a.Seal("old command");
  const Bytes old_from_b = b->Seal("old wrench");
  ASSERT_EQ(b->Open(old_from_a, 0.5), "old command");
  // B restarts (a later epoch): new ephemeral keys on its side, a new handshake.
  b = std::make_unique<Site>(kb, ka.public_key, 3000, 10);
  EXPECT_EQ(b->Open(old_from_a, 10), "<dropped>") << "no session yet";
  Handshake(a, *b, 10);
  ASSERT_TRUE(b->link.established());
  EXPECT_EQ(b->Open(old_from_a, 11), "<dropped>") << "the old session's datagram opened again";
  EXPECT_EQ(a.Open(old_from_b, 20), "<dropped>") << "after the grace time the old keys are gone";
  EXPECT_EQ(b->Open(a.Seal("new command"), 11), "new command");
}

TEST_F(SecureLinkTest, RekeyingKeepsDataFlowingAndRetiresTheOldKeys) {
  SecureLinkConfig c;
  c.rekey_period_s = 10;
  c.key_grace_s = 2;
  Site a(ka, kb.public_key, 1000, 0, c), b(kb, ka.public_key, 2000, 0, c);
  Handshake(a, b, 0);
  const Bytes before = a.Seal("before");
  int opened = 0;
  // 20 s in 10 ms steps, HELLOs exchanged as they fall due, data every step.
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 0.01;
    const Bytes ha = a.Hello(t), hb = b.Hello(t);
    if (!ha.empty()) b.Open(ha, t);
    if (!hb.empty()) a.Open(hb, t);
    if (b.Open(a.Seal("x"), t) == "x") ++opened;
  }
  EXPECT_GE(a.link.counters().rekeys + b.link.counters().rekeys, 2);
  EXPECT_EQ(opened, 2000) << "a datagram was lost across a rekey";
  EXPECT_EQ(b.Open(before, 20), "<dropped>") << "a retired key still opens";
}

TEST_F(SecureLinkTest, ThisSitesOwnPublicKeyAsThePeerIsRefused) {
  EXPECT_THROW(SecureLink(ka, ka.public_key, {}, 1, 0), std::runtime_error);
}

}  // namespace
}  // namespace tp::bridge
