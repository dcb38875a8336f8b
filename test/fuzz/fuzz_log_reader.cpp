// The event-log reader behind tp-log info/replay/export and tp-report (a log file can come from
// anywhere): any bytes read as a file give only complete events whose channel and data lie inside
// the file, counted consistently (complete bytes never exceed the file), and never crash.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tools/log/log_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/tp_fuzz_log_reader_" + std::to_string(getpid()) + ".lcm";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  int64_t bytes = 0;
  const tp::log::ReadSummary s = tp::log::ForEachEvent(path, [&](const tp::log::EventView& e) {
    if (e.channel == nullptr || e.size < 0 || (e.size > 0 && e.data == nullptr)) std::abort();
    bytes += static_cast<int64_t>(e.channel->size()) + e.size;
    return true;
  });
  if (s.complete_bytes > s.file_bytes || s.file_bytes != static_cast<int64_t>(size) || bytes > s.complete_bytes ||
      s.trailing_bytes() < 0) {
    std::abort();
  }
  return 0;
}
