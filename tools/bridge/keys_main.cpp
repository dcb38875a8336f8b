// tp-keys --out FILE: makes a site's key pair for the authenticated bridge link. Writes the private
// key file (mode 0600, refused if it exists) and FILE.pub, and prints the public key to give to
// the other site (its bridge's security.peer_public_key or --peer-key).
#include <iostream>

#include "common/runtime/cli.hpp"
#include "tools/bridge/site_keys.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Makes a site's key pair for the authenticated tp-bridge link"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::string out;
  bool show = false;
  app.add_option("--out", out, "private key file to create (mode 0600; FILE.pub beside it)")->required();
  app.add_flag("--public", show, "print the public key of an existing key file instead");
  return tp::RunMain(app, argc, argv, &common, [&] {
    if (show) {
      std::cout << tp::bridge::KeyToHex(tp::bridge::LoadSiteKeys(out).public_key) << "\n";
      return 0;
    }
    const tp::bridge::SiteKeys keys = tp::bridge::GenerateSiteKeys();
    tp::bridge::WriteSiteKeys(keys, out);
    std::cerr << "tp-keys: wrote " << out << " (private, mode 0600: never copy it off this host) and "
              << out << ".pub; give the other site this public key:\n";
    std::cout << tp::bridge::KeyToHex(keys.public_key) << "\n";
    return 0;
  });
}
