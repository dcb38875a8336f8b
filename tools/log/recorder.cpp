#include "tools/log/recorder.hpp"

#include <stdio_ext.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

namespace tp::log {

Recorder::Recorder(const std::string& log_path)
    : path_(log_path), file_(std::make_unique<lcm::LogFile>(log_path, "w")) {
  if (!file_->good()) throw std::runtime_error(log_path + ": cannot create the event log");
}

Recorder::~Recorder() = default;

bool Recorder::Write(const std::string& channel, const void* data, int size, int64_t utime) {
  if (full_) {
    ++write_errors_;
    return false;
  }
  lcm::LogEvent e;
  e.eventnum = events_;
  e.timestamp = utime;
  e.channel = channel;
  e.datalen = size;
  e.data = const_cast<void*>(data);
  FILE* f = file_->getFilePtr();
  if (file_->writeEvent(&e) != 0 || std::fflush(f) != 0) {
    // Disk full or an I/O error: drop what stdio still buffers, cut the file back to the last
    // complete event, and write nothing more (a later write could succeed and leave a torn event
    // in the middle of the log).
    __fpurge(f);
    if (::ftruncate(fileno(f), good_bytes_) == 0) std::fseek(f, good_bytes_, SEEK_SET);
    full_ = true;
    ++write_errors_;
    return false;
  }
  good_bytes_ = std::ftell(f);
  ++events_;
  bytes_ += size;
  ++per_channel_[channel];
  return true;
}

}  // namespace tp::log
