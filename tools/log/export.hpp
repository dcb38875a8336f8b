#pragma once
// `tp-log export --csv`: one CSV file per channel with the decoded fields.
#include <cstdint>
#include <string>
#include <vector>

#include "common/lcmreflect/schema.hpp"
#include "tools/log/log_io.hpp"

namespace tp::log {

struct ExportedFile {
  std::string channel;
  std::string path;
  int64_t rows = 0;
  int64_t skipped = 0;   // messages that did not decode
};

struct ExportResult {
  std::vector<ExportedFile> files;
  std::vector<std::string> warnings;   // channels of unknown type, decode errors
};

// Writes out_dir/<channel>.csv for every channel matching `filter` whose type is known. Columns:
// the flattened fields in declaration order (arrays as name[i], nested members as a.b; for the
// project's types this starts with utime, seq), then log_utime (the event's receive time); a type
// without a leading utime gets a first column utime = log_utime. Variable-length arrays get the
// columns of their longest occurrence; shorter rows leave those cells empty. Booleans are 1/0,
// reals in shortest round-trip form. Reads the log twice (columns, then rows).
// Throws std::runtime_error on I/O errors.
ExportResult ExportCsv(const LogParts& log, const lcmreflect::TypeRegistry& types,
                       ChannelFilter& filter, const std::string& out_dir);

// A channel name as a file name: characters other than [A-Za-z0-9_.-] become '_'.
std::string ChannelFileName(const std::string& channel);

}  // namespace tp::log
