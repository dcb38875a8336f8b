#include "common/runtime/log_parts.hpp"

#include <cstdio>
#include <filesystem>

namespace tp {

namespace fs = std::filesystem;

std::string LogPartPath(const std::string& first, int index) {
  if (index == 0) return first;
  const fs::path p(first);
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, ".%03d", index);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

LogParts FindLogParts(const std::string& first) {
  LogParts parts{first};
  std::error_code ec;
  for (int i = 1; fs::is_regular_file(LogPartPath(first, i), ec); ++i) parts.push_back(LogPartPath(first, i));
  return parts;
}

}  // namespace tp
