#pragma once
// YAML configuration into plain structs. Every error names the file, the key path and the value.
//
//   tp::ConfigNode root = tp::ConfigNode::LoadFile("arm.yaml");
//   cfg.mass = root.Get("admittance.mass_kg", cfg.mass, tp::Range{0.1, 100});   // optional key
//   cfg.side = root.Require<std::string>("side");                               // required key
//   auto wheels = root.Child("wheels");                                         // section
//   root.CheckAllKeysUsed();   // unknown keys -> error naming each
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace tp {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class ConfigNode {
 public:
  // Loads a YAML file; throws ConfigError naming the file on I/O or syntax errors.
  static ConfigNode LoadFile(const std::string& path);
  // Parses YAML text; `origin` names it in error messages.
  static ConfigNode LoadString(const std::string& text, const std::string& origin = "<string>");
  // An empty section (all keys take their defaults).
  static ConfigNode Empty(const std::string& origin = "<defaults>");

  bool Has(const std::string& key) const;
  // Optional scalar: returns `fallback` when absent. Dotted keys walk into sections.
  template <class T>
  T Get(const std::string& key, const T& fallback, Range range = {}) const;
  // Required scalar.
  template <class T>
  T Require(const std::string& key, Range range = {}) const;
  // Fixed-size or variable list of numbers; `expected_size` < 0 accepts any size.
  std::vector<double> GetList(const std::string& key, const std::vector<double>& fallback,
                              int expected_size = -1, Range range = {}) const;
  // One of `allowed` strings.
  std::string GetChoice(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& allowed) const;
  // A section (map); absent sections give an empty section.
  ConfigNode Child(const std::string& key) const;
  // A sequence of sections.
  std::vector<ConfigNode> Children(const std::string& key) const;
  // Keys of this section, in file order (for free-form maps like environment variables).
  std::vector<std::string> Keys() const;
  // Throws ConfigError naming every key in this section and its children that nothing read.
  void CheckAllKeysUsed() const;

  const std::string& file() const { return state_->file; }
  std::string path(const std::string& key) const;  // "section.key" for messages
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  const YAML::Node& yaml() const { return node_; }

 private:
  struct State {
    std::string file;
    std::set<std::string> used;  // full key paths read
  };
  ConfigNode(YAML::Node node, std::shared_ptr<State> state, std::string prefix)
      : node_(std::move(node)), state_(std::move(state)), prefix_(std::move(prefix)) {}
  YAML::Node Find(const std::string& key) const;  // marks used; undefined node if absent
  void CollectUnused(const YAML::Node& node, const std::string& prefix,
                     std::vector<std::string>* out) const;
  template <class T>
  T Convert(const std::string& key, const YAML::Node& n, Range range) const;

  YAML::Node node_;
  std::shared_ptr<State> state_;
  std::string prefix_;
};

// A stack, scenario or config file named on a command line. A path (it contains '/' or ends in
// ".yaml") is used as given; only a bare name is looked up, as
// $TP_ROOT/config/<folder>/<name>.yaml (./config/... when TP_ROOT is unset). Throws ConfigError
// naming the argument, the file looked for and the fix when it does not exist.
std::string ResolveNamedFile(const std::string& name_or_path, const std::string& folder);

// A file named inside a config file (`robot_file: robot.yaml`): an absolute `path` as given;
// otherwise relative to the folder of the file `node` was read from (when that origin is an
// absolute path or an existing file), else relative to $TP_ROOT/config, else as given. Normalised
// lexically; the file is not required to exist.
std::string ResolveConfigPath(const ConfigNode& node, const std::string& path);

}  // namespace tp

#include "common/config/config_impl.hpp"
