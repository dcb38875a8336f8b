#include "common/config/config.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace tp {

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file (check the path)");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadString(ss.str(), path);
}

ConfigNode ConfigNode::LoadString(const std::string& text, const std::string& origin) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                      ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) throw ConfigError(origin + ": top level must be a map of keys to values");
  auto state = std::make_shared<State>();
  state->file = origin;
  return ConfigNode(node, state, "");
}

ConfigNode ConfigNode::Empty(const std::string& origin) { return LoadString("{}", origin); }

std::string ConfigNode::path(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

void ConfigNode::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(state_->file + ": key '" + path(key) + "': " + what);
}

YAML::Node ConfigNode::Find(const std::string& key) const {
  YAML::Node cur;
  cur.reset(node_);
  std::string walked = prefix_;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& const_cur = cur;  // const operator[] does not insert missing keys
    YAML::Node next = const_cur[part];
    walked = walked.empty() ? part : walked + "." + part;
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    state_->used.insert(walked);
    if (dot == std::string::npos) return next;
    cur.reset(next);
    start = dot + 1;
  }
}

bool ConfigNode::Has(const std::string& key) const {
  YAML::Node n = Find(key);
  return n.IsDefined() && !n.IsNull();
}

std::vector<double> ConfigNode::GetList(const std::string& key,
                                        const std::vector<double>& fallback, int expected_size,
                                        Range range) const {
  YAML::Node n = Find(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsSequence()) Fail(key, "expected a list of numbers like [1.0, 2.0]");
  if (expected_size >= 0 && static_cast<int>(n.size()) != expected_size) {
    Fail(key, "expected " + std::to_string(expected_size) + " numbers, got " +
                  std::to_string(n.size()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    out.push_back(Convert<double>(key + "[" + std::to_string(i) + "]", n[i], range));
  }
  return out;
}

std::string ConfigNode::GetChoice(const std::string& key, const std::string& fallback,
                                  const std::vector<std::string>& allowed) const {
  const std::string v = Get<std::string>(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Fail(key, "value '" + v + "' is not one of: " + list);
}

ConfigNode ConfigNode::Child(const std::string& key) const {
  YAML::Node n = Find(key);
  if (!n.IsDefined() || n.IsNull()) return ConfigNode(YAML::Node(YAML::NodeType::Map), state_, path(key));
  if (!n.IsMap()) Fail(key, "expected a section (map of keys to values)");
  return ConfigNode(n, state_, path(key));
}

std::vector<ConfigNode> ConfigNode::Children(const std::string& key) const {
  YAML::Node n = Find(key);
  std::vector<ConfigNode> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) Fail(key, "expected a list of sections");
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw ConfigError(state_->file + ": key '" + p + "': expected a section");
    state_->used.insert(p);
    out.push_back(ConfigNode(n[i], state_, p));
  }
  return out;
}

namespace {
// Map keys must be plain scalars; YAML also allows lists and maps as keys, which no config uses.
std::string KeyText(const YAML::Node& key, const std::string& file) {
  if (!key.IsScalar()) {
    throw ConfigError(file + ": a map key is not a plain name (complex YAML keys are not supported)");
  }
  return key.Scalar();
}
}  // namespace

std::vector<std::string> ConfigNode::Keys() const {
  std::vector<std::string> keys;
  if (!node_.IsMap()) return keys;
  for (auto it = node_.begin(); it != node_.end(); ++it) keys.push_back(KeyText(it->first, state_->file));
  return keys;
}

void ConfigNode::CollectUnused(const YAML::Node& node, const std::string& prefix,
                               std::vector<std::string>* out) const {
  if (!node.IsMap()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string k = KeyText(it->first, state_->file);
    const std::string p = prefix.empty() ? k : prefix + "." + k;
    if (!state_->used.count(p)) {
      out->push_back(p);
      continue;
    }
    if (it->second.IsMap()) CollectUnused(it->second, p, out);
    if (it->second.IsSequence()) {
      for (size_t i = 0; i < it->second.size(); ++i) {
        const std::string pi = p + "[" + std::to_string(i) + "]";
        if (state_->used.count(pi)) CollectUnused(it->second[i], pi, out);
      }
    }
  }
}

void ConfigNode::CheckAllKeysUsed() const {
  std::vector<std::string> unused;
  CollectUnused(node_, prefix_, &unused);
  if (unused.empty()) return;
  std::string list;
  for (const auto& u : unused) list += (list.empty() ? "'" : ", '") + u + "'";
  throw ConfigError(state_->file + ": unknown key(s) " + list +
                    " (misspelt? see the documented keys in the default config)");
}

std::string ResolveNamedFile(const std::string& name_or_path, const std::string& folder) {
  namespace fs = std::filesystem;
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() >= 5 &&
                        name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0);
  std::error_code ec;
  if (is_path) {
    if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
    throw ConfigError(name_or_path + ": no such file (a path is used as given; only a bare name is "
                      "looked up in config/" + folder + "/)");
  }
  const char* root = std::getenv("TP_ROOT");
  const fs::path dir = fs::path(root && *root ? root : ".") / "config" / folder;
  const fs::path file = dir / (name_or_path + ".yaml");
  if (fs::is_regular_file(file, ec)) return file.string();
  std::set<std::string> stems;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml") stems.insert(e.path().stem().string());
  std::string names;
  for (const auto& n : stems) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError("'" + name_or_path + "': no " + file.string() + " (names in " + dir.string() +
                    ": " + (names.empty() ? "none" : names) + "; or give a path)");
}

std::string ResolveConfigPath(const ConfigNode& node, const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (p.is_absolute()) return path;
  const fs::path origin(node.file());
  std::error_code ec;
  if (origin.is_absolute() || fs::is_regular_file(origin, ec))
    return (origin.parent_path() / p).lexically_normal().string();
  if (const char* root = std::getenv("TP_ROOT"); root && *root)
    return (fs::path(root) / "config" / p).lexically_normal().string();
  return path;
}

}  // namespace tp
