#include "tools/log/session.hpp"

#include <pwd.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "common/config/stack.hpp"

namespace tp::log {

namespace fs = std::filesystem;

namespace {

void EmitFiles(YAML::Emitter& out, const char* key, const std::vector<CopiedFile>& files) {
  out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (const auto& f : files)
    out << YAML::BeginMap << YAML::Key << "source" << YAML::Value << f.source << YAML::Key << "copy"
        << YAML::Value << f.copy << YAML::EndMap;
  out << YAML::EndSeq;
}

std::vector<CopiedFile> ReadFiles(const YAML::Node& n) {
  std::vector<CopiedFile> files;
  if (n && n.IsSequence())
    for (const auto& f : n) files.push_back({f["source"].as<std::string>(""), f["copy"].as<std::string>("")});
  return files;
}

std::string RunLine(const std::string& command) {
  std::string out;
  if (FILE* p = popen(command.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof(buf), p)) out += buf;
    if (pclose(p) != 0) return "";
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void WriteManifest(const std::string& path, const Manifest& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "session" << YAML::Value << m.session;
  out << YAML::Key << "tool" << YAML::Value << m.tool;
  out << YAML::Key << "tool_version" << YAML::Value << m.tool_version;
  out << YAML::Key << "host" << YAML::Value << m.host;
  out << YAML::Key << "user" << YAML::Value << m.user;
  out << YAML::Key << "start_time" << YAML::Value << IsoTime(m.start_utime);
  out << YAML::Key << "start_utime" << YAML::Value << m.start_utime;
  out << YAML::Key << "end_time" << YAML::Value << (m.end_utime ? IsoTime(m.end_utime) : "");
  out << YAML::Key << "end_utime" << YAML::Value << m.end_utime;
  out << YAML::Key << "clean_stop" << YAML::Value << m.clean_stop;
  out << YAML::Key << "lcm_url" << YAML::Value << m.lcm_url;
  out << YAML::Key << "channels" << YAML::Value << YAML::DoubleQuoted << m.channels;
  out << YAML::Key << "command_line" << YAML::Value << YAML::Flow << m.command_line;
  out << YAML::Key << "git" << YAML::Value << YAML::BeginMap << YAML::Key << "revision"
      << YAML::Value << m.git_revision << YAML::Key << "dirty" << YAML::Value << m.git_dirty
      << YAML::EndMap;
  out << YAML::Key << "log" << YAML::Value << m.log;
  out << YAML::Key << "logs" << YAML::Value << YAML::Flow << (m.logs.empty() ? std::vector<std::string>{m.log} : m.logs);
  out << YAML::Key << "events" << YAML::Value << m.events;
  out << YAML::Key << "bytes" << YAML::Value << m.bytes;
  EmitFiles(out, "stack", m.stack);
  EmitFiles(out, "configs", m.configs);
  out << YAML::Key << "note" << YAML::Value << m.note;
  out << YAML::EndMap;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << "# tp-log session manifest (README.md, Tools; tools/log/session.hpp)\n" << out.c_str() << "\n";
    f.close();  // a full disk often shows only here
    if (!f) {
      fs::remove(tmp);
      throw std::runtime_error(tmp + ": cannot write (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": " + ec.message());
}

Manifest ReadManifest(const std::string& path) {
  YAML::Node n;
  try {
    n = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  Manifest m;
  try {
    m.session = n["session"].as<std::string>("");
    m.tool = n["tool"].as<std::string>("");
    m.tool_version = n["tool_version"].as<std::string>("");
    m.host = n["host"].as<std::string>("");
    m.user = n["user"].as<std::string>("");
    m.start_utime = n["start_utime"].as<int64_t>(0);
    m.end_utime = n["end_utime"].as<int64_t>(0);
    m.clean_stop = n["clean_stop"].as<bool>(false);
    m.lcm_url = n["lcm_url"].as<std::string>("");
    m.channels = n["channels"].as<std::string>("");
    if (n["command_line"]) m.command_line = n["command_line"].as<std::vector<std::string>>();
    m.git_revision = n["git"]["revision"].as<std::string>("");
    m.git_dirty = n["git"]["dirty"].as<bool>(false);
    m.log = n["log"].as<std::string>("log.lcm");
    m.logs = n["logs"] ? n["logs"].as<std::vector<std::string>>() : std::vector<std::string>{m.log};
    m.events = n["events"].as<int64_t>(0);
    m.bytes = n["bytes"].as<int64_t>(0);
    m.stack = ReadFiles(n["stack"]);
    m.configs = ReadFiles(n["configs"]);
    m.note = n["note"].as<std::string>("");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return m;
}

std::string IsoTime(int64_t utime) {
  const time_t secs = static_cast<time_t>(utime / 1000000);
  tm local{};
  localtime_r(&secs, &local);
  char date[32], zone[8];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%S", &local);
  std::strftime(zone, sizeof(zone), "%z", &local);  // +0200
  const std::string z(zone);
  char out[64];
  std::snprintf(out, sizeof(out), "%s.%03d%s:%s", date, static_cast<int>((utime / 1000) % 1000),
                z.substr(0, 3).c_str(), z.size() >= 5 ? z.substr(3, 2).c_str() : "00");
  return out;
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

std::string UserName() {
  if (const passwd* pw = getpwuid(getuid())) return pw->pw_name;
  const char* u = std::getenv("USER");
  return u ? u : "unknown";
}

std::string GitRevision(const std::string& root, bool* dirty) {
  const std::string q = ShellQuote(root);
  const std::string rev = RunLine("git -C " + q + " rev-parse HEAD 2>/dev/null");
  if (rev.empty()) {
    if (dirty) *dirty = false;
    return "unknown";
  }
  if (dirty)
    *dirty = !RunLine("git -C " + q + " status --porcelain --untracked-files=no 2>/dev/null").empty();
  return rev;
}

std::string SourceRoot() {
  if (const char* r = std::getenv("TP_ROOT"); r && *r) return r;
  return TP_SOURCE_DIR;
}

std::string CreateSessionFolder(const std::string& dir, const std::string& name, int64_t utime) {
  if (!name.empty() &&
      (name == "." || name == ".." || name.find('/') != std::string::npos || name.size() > 200))
    throw std::runtime_error("--name '" + name + "': use a plain folder name (no '/')");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create (" + ec.message() + ")");
  if (!name.empty()) {
    const fs::path p = fs::path(dir) / name;
    if (!fs::create_directory(p, ec) || ec)
      throw std::runtime_error(p.string() + (fs::exists(p) ? ": session exists already; choose another --name"
                                                           : ": cannot create (" + ec.message() + ")"));
    return p.string();
  }
  const time_t secs = static_cast<time_t>(utime / 1000000);
  tm local{};
  localtime_r(&secs, &local);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &local);
  for (int k = 1; k < 1000; ++k) {
    const fs::path p = fs::path(dir) / (k == 1 ? std::string(stamp) : std::string(stamp) + "-" + std::to_string(k));
    if (fs::create_directory(p, ec) && !ec) return p.string();
  }
  throw std::runtime_error(dir + ": cannot create a session folder named " + stamp);
}

std::vector<std::string> StackChain(const std::string& stack_path) {
  std::vector<std::string> chain;
  std::set<std::string> seen;
  std::string path = fs::absolute(stack_path).lexically_normal().string();
  while (!path.empty() && seen.insert(path).second) {
    chain.push_back(path);
    YAML::Node n;
    try {
      n = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
    const std::string ext = n["extends"] ? n["extends"].as<std::string>("") : "";
    path = ext.empty() ? "" : (fs::path(path).parent_path() / ext).lexically_normal().string();
  }
  return chain;
}

std::vector<std::string> StackCommandFiles(const std::string& stack_path) {
  const StackSpec stack = LoadStack(stack_path, {});
  std::vector<std::string> files;
  std::set<std::string> seen;
  for (const ProcessSpec& p : stack.processes) {
    for (size_t k = 1; k < p.command.size(); ++k) {
      std::string arg = p.command[k];
      if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos)
        arg = arg.substr(eq + 1);  // --config=FILE
      std::error_code ec;
      if (arg.empty() || arg[0] == '-' || !fs::is_regular_file(arg, ec)) continue;
      const std::string abs = fs::absolute(arg).lexically_normal().string();
      if (seen.insert(abs).second) files.push_back(abs);
    }
  }
  return files;
}

CopiedFile CopyIntoSession(const std::string& session_dir, const std::string& subdir,
                           const std::string& source) {
  std::error_code ec;
  const fs::path src = fs::absolute(source).lexically_normal();
  if (!fs::is_regular_file(src, ec)) throw std::runtime_error(source + ": no such file to record");
  const fs::path dir = fs::path(session_dir) / subdir;
  fs::create_directories(dir, ec);
  fs::path dst = dir / src.filename();
  for (int k = 2; fs::exists(dst); ++k)
    dst = dir / (src.stem().string() + "-" + std::to_string(k) + src.extension().string());
  fs::copy_file(src, dst, ec);
  if (ec) throw std::runtime_error(source + ": cannot copy into " + dir.string() + " (" + ec.message() + ")");
  return {src.string(), (fs::path(subdir) / dst.filename()).string()};
}

}  // namespace tp::log
