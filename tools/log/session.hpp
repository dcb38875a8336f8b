#pragma once
// Session folders of `tp-log record`: sessions/<name>/{log.lcm, manifest.yaml, stack/, config/}.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tp::log {

// Files copied into a session: where they came from and where the copy is (relative to the folder).
struct CopiedFile {
  std::string source;   // absolute path at recording time
  std::string copy;     // e.g. "config/haptic_arm.yaml"
};

struct Manifest {
  std::string session;          // folder name
  std::string tool = "tp-log";
  std::string tool_version;
  std::string host;
  std::string user;
  std::string lcm_url;
  std::string channels;         // the recording's channel regex
  std::vector<std::string> command_line;
  std::string git_revision;     // "unknown" when not in a git checkout
  bool git_dirty = false;       // uncommitted changes to tracked files at recording time
  int64_t start_utime = 0;
  int64_t end_utime = 0;        // 0 while recording (or when the recorder was killed)
  bool clean_stop = false;      // the recorder finished normally
  int64_t events = 0;
  int64_t bytes = 0;
  std::string log = "log.lcm";
  std::vector<std::string> logs;    // every part of the log in order (file names; one without a split)
  std::vector<CopiedFile> stack;    // the stack file and the files it extends
  std::vector<CopiedFile> configs;  // --config files and files named in the stack's commands
  std::string note;                 // --note
};

// Writes the manifest atomically (temporary file + rename), so a reader never sees half of it.
void WriteManifest(const std::string& path, const Manifest& m);
// Reads a manifest; throws std::runtime_error naming the file when it cannot be read or parsed.
Manifest ReadManifest(const std::string& path);

// ISO 8601 local time with offset, e.g. "2024-05-02T14:03:07.123+02:00".
std::string IsoTime(int64_t utime);
std::string HostName();
std::string UserName();
// `git rev-parse HEAD` in `root` (and whether tracked files differ); "unknown" when not a checkout.
std::string GitRevision(const std::string& root, bool* dirty);
// The folder whose git revision a session records: $TP_ROOT, else the source tree of this build.
std::string SourceRoot();

// Creates dir/name (name given) or dir/<YYYYmmdd-HHMMSS>[-N] (name empty). Throws
// std::runtime_error when the name is invalid or, for a given name, the folder already exists.
std::string CreateSessionFolder(const std::string& dir, const std::string& name, int64_t utime);

// The stack file and every file it `extends:` (recursively, relative to each file's folder).
std::vector<std::string> StackChain(const std::string& stack_path);
// Regular files named as arguments of the stack's process commands (configs, scenarios), after
// the stack's variable expansion with its default vars.
std::vector<std::string> StackCommandFiles(const std::string& stack_path);
// Copies `source` into session_dir/subdir/ (basename; "-2", "-3" before the extension when taken).
// Throws std::runtime_error when it cannot be read or written.
CopiedFile CopyIntoSession(const std::string& session_dir, const std::string& subdir,
                           const std::string& source);

}  // namespace tp::log
