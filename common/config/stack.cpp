#include "common/config/stack.hpp"

#include <cstdlib>

namespace tp {

std::string ExpandVars(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '{') {
      const size_t end = text.find('}', i + 2);
      if (end == std::string::npos) throw ConfigError(where + ": unterminated ${ in '" + text + "'");
      std::string name = text.substr(i + 2, end - i - 2);
      std::string fallback;
      bool has_fallback = false;
      if (const size_t dash = name.find(":-"); dash != std::string::npos) {
        fallback = name.substr(dash + 2);
        name = name.substr(0, dash);
        has_fallback = true;
      }
      if (auto it = vars.find(name); it != vars.end()) {
        out += it->second;
      } else if (const char* e = std::getenv(name.c_str())) {
        out += e;
      } else if (has_fallback) {
        out += fallback;
      } else {
        throw ConfigError(where + ": variable ${" + name + "} is not defined (pass --var " + name +
                          "=VALUE or set it in the environment)");
      }
      i = end + 1;
    } else {
      out += text[i++];
    }
  }
  return out;
}

namespace {

using Vars = std::map<std::string, std::string>;

// `env:`, every value with the variables expanded.
void ReadEnv(const ConfigNode& env_section, const Vars& vars, const std::string& path,
             std::map<std::string, std::string>* env) {
  for (const auto& key : env_section.Keys()) {
    (*env)[key] = ExpandVars(env_section.Get<std::string>(key, ""), vars, path + ": env." + key);
  }
}

// A stack file with `extends: BASE`: the base stack (BASE relative to the file's folder) with
// this file's name, lcm_url, group and env on top; its vars are defaults the caller's override.
StackSpec LoadExtendingStack(const ConfigNode& root, const std::string& path,
                             const std::string& base, const Vars& vars) {
  const std::string dir = path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
  const std::string base_path = base[0] == '/' ? base : dir + "/" + base;
  // The extending file's vars win over the base's defaults.
  Vars merged = vars;
  const ConfigNode own_vars = root.Child("vars");
  for (const auto& key : own_vars.Keys()) {
    if (!merged.count(key)) merged[key] = ExpandVars(own_vars.Get<std::string>(key, ""), merged, path + ": vars." + key);
  }
  StackSpec s = LoadStack(base_path, merged);
  s.file = path;
  s.name = root.Get<std::string>("name", s.name);
  if (root.Has("lcm_url")) s.lcm_url = ExpandVars(root.Get<std::string>("lcm_url", ""), merged, path + ": lcm_url");
  s.default_group = root.Get<std::string>("group", s.default_group);
  ReadEnv(root.Child("env"), merged, path, &s.env);
  if (root.Has("processes")) root.Fail("processes", "a stack that extends another cannot add processes");
  root.CheckAllKeysUsed();
  return s;
}

// One entry of `processes:`, its command with the variables expanded.
ProcessSpec ReadProcess(const ConfigNode& p, const Vars& vars, const std::string& path) {
  ProcessSpec ps;
  ps.name = p.Require<std::string>("name");
  ps.group = p.Get<std::string>("group", "");
  if (!p.Has("command")) p.Fail("command", "required key is missing; add e.g. [tp-platform, --config, FILE]");
  const YAML::Node cmd = p.yaml()["command"];
  if (!cmd.IsSequence() || cmd.size() == 0) {
    p.Fail("command", "expected a non-empty list like [tp-platform, --config, FILE]");
  }
  for (size_t i = 0; i < cmd.size(); ++i) {
    if (!cmd[i].IsScalar()) p.Fail("command", "every argument must be a string");
    ps.command.push_back(ExpandVars(cmd[i].Scalar(), vars, path + ": " + p.path("command")));
  }
  const std::string r = p.GetChoice("restart", "on-failure", {"never", "on-failure", "always"});
  ps.restart = r == "never" ? RestartPolicy::kNever
               : r == "always" ? RestartPolicy::kAlways
                               : RestartPolicy::kOnFailure;
  ps.max_restarts = p.Get("max_restarts", ps.max_restarts, Range{0, 1000});
  ps.backoff_initial_s = p.Get("backoff_initial_s", ps.backoff_initial_s, Range{0.0, 60});
  ps.backoff_max_s = p.Get("backoff_max_s", ps.backoff_max_s, Range{0.0, 600});
  ps.start_delay_s = p.Get("start_delay_s", ps.start_delay_s, Range{0.0, 60});
  ps.stop_timeout_s = p.Get("stop_timeout_s", ps.stop_timeout_s, Range{0.0, 60});
  ps.stop_stack_on_exit = p.Get("stop_stack_on_exit", false);
  return ps;
}

}  // namespace

StackSpec LoadStack(const std::string& path, const std::map<std::string, std::string>& vars_in) {
  auto root = ConfigNode::LoadFile(path);
  auto vars = vars_in;
  if (!vars.count("TP_ROOT")) {
    const char* r = std::getenv("TP_ROOT");
    vars["TP_ROOT"] = r ? r : ".";
  }
  const std::string base = root.Get<std::string>("extends", "");
  if (!base.empty()) return LoadExtendingStack(root, path, base, vars);
  StackSpec s;
  s.file = path;
  s.name = root.Get<std::string>("name", path);
  s.default_group = root.Get<std::string>("group", "");
  const ConfigNode var_section = root.Child("vars");
  for (const auto& key : var_section.Keys()) {
    const std::string value = var_section.Get<std::string>(key, "");
    if (!vars.count(key)) vars[key] = ExpandVars(value, vars, path + ": vars." + key);
  }
  s.lcm_url = ExpandVars(root.Get<std::string>("lcm_url", ""), vars, path + ": lcm_url");
  ReadEnv(root.Child("env"), vars, path, &s.env);
  for (const auto& p : root.Children("processes")) {
    ProcessSpec ps = ReadProcess(p, vars, path);
    for (const auto& existing : s.processes) {
      if (existing.name == ps.name) p.Fail("name", "duplicate process name '" + ps.name + "'");
    }
    s.processes.push_back(std::move(ps));
  }
  if (s.processes.empty()) throw ConfigError(path + ": key 'processes': the stack has no processes");
  root.CheckAllKeysUsed();
  return s;
}

}  // namespace tp
