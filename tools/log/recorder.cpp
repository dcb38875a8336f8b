#include "tools/log/recorder.hpp"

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
  lcm::LogEvent e;
  e.eventnum = events_;
  e.timestamp = utime;
  e.channel = channel;
  e.datalen = size;
  e.data = const_cast<void*>(data);
  if (file_->writeEvent(&e) != 0 || std::fflush(file_->getFilePtr()) != 0) {
    ++write_errors_;
    return false;
  }
  ++events_;
  bytes_ += size;
  ++per_channel_[channel];
  return true;
}

}  // namespace tp::log
