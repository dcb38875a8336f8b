// Key files: written private (0600), read back, refused when others can read them or they are
// not a key pair.
#include "tools/bridge/site_keys.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace tp::bridge {
namespace {

namespace fs = std::filesystem;

class SiteKeysTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tp_keys_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(SiteKeysTest, AWrittenKeyFileIsPrivateAndReadsBack) {
  const SiteKeys k = GenerateSiteKeys();
  WriteSiteKeys(k, Path("site.key"));
  struct stat st {};
  ASSERT_EQ(stat(Path("site.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const SiteKeys back = LoadSiteKeys(Path("site.key"));
  EXPECT_EQ(back.public_key, k.public_key);
  EXPECT_EQ(back.secret_key, k.secret_key);
  std::ifstream pub(Path("site.key.pub"));
  std::string hex;
  pub >> hex;
  EXPECT_EQ(ParsePublicKey(hex, "pub"), k.public_key);
  EXPECT_THROW(WriteSiteKeys(k, Path("site.key")), std::runtime_error) << "overwrote a key file";
}

TEST_F(SiteKeysTest, AKeyFileOthersCanReadIsRefusedWithTheFix) {
  WriteSiteKeys(GenerateSiteKeys(), Path("site.key"));
  chmod(Path("site.key").c_str(), 0644);
  try {
    LoadSiteKeys(Path("site.key"));
    FAIL() << "a world-readable key was used";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
}

TEST_F(SiteKeysTest, AFileWhosePublicKeyIsNotItsSecretsIsRefused) {
  const SiteKeys a = GenerateSiteKeys(), b = GenerateSiteKeys();
  {
    std::ofstream f(Path("mixed.key"));
    f << "secret " << KeyToHex(PublicKey(a.secret_key)) << "\npublic " << KeyToHex(b.public_key) << "\n";
  }
  chmod(Path("mixed.key").c_str(), 0600);
  EXPECT_THROW(LoadSiteKeys(Path("mixed.key")), std::runtime_error);
  EXPECT_THROW(LoadSiteKeys(Path("missing.key")), std::runtime_error);
  EXPECT_THROW(ParsePublicKey("abc", "peer"), std::invalid_argument);
  EXPECT_THROW(ParsePublicKey(std::string(64, 'g'), "peer"), std::invalid_argument);
}

}  // namespace
}  // namespace tp::bridge
