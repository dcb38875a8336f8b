#include "tools/log/recorder.hpp"

#include "tools/log/log_io.hpp"

#include <stdio_ext.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

namespace tp::log {

Recorder::Recorder(const std::string& log_path, int64_t split_bytes)
    : first_path_(log_path), path_(log_path), split_bytes_(split_bytes), parts_{log_path},
      file_(std::make_unique<lcm::LogFile>(log_path, "w")) {
  if (!file_->good()) throw std::runtime_error(log_path + ": cannot create the event log");
}

// Closes the current part (complete: every event was flushed) and starts the next one.
bool Recorder::OpenNextPart() {
  const std::string next = LogPartPath(first_path_, static_cast<int>(parts_.size()));
  auto file = std::make_unique<lcm::LogFile>(next, "w");
  if (!file->good()) return false;
  file_ = std::move(file);
  path_ = next;
  parts_.push_back(next);
  good_bytes_ = 0;
  return true;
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
  // Sync word, event number, timestamp, channel length, data length, channel, data.
  const int64_t event_bytes = 4 + 8 + 8 + 4 + 4 + static_cast<int64_t>(channel.size()) + size;
  if (split_bytes_ > 0 && good_bytes_ > 0 && good_bytes_ + event_bytes > split_bytes_ && !OpenNextPart()) {
    full_ = true;
    ++write_errors_;
    return false;
  }
  FILE* f = file_->getFilePtr();
  if (file_->writeEvent(&e) != 0 || std::fflush(f) != 0) {
    // Disk full or an I/O error: drop what stdio still buffers, cut the file back to the last
    // complete event, and write nothing more (a later write could succeed and leave a torn event
    // in the middle of the log).
    __fpurge(f);
    if (::ftruncate(fileno(f), good_bytes_) == 0) std::fseek(f, good_bytes_, SEEK_SET);
    if (good_bytes_ == 0 && parts_.size() > 1) {  // a new part that holds nothing
      file_.reset();
      std::remove(path_.c_str());
      parts_.pop_back();
      path_ = parts_.back();
    }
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
