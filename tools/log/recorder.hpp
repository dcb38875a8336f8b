#pragma once
// Writes an LCM event log one event at a time, each flushed to the kernel before the next is
// taken, so a recorder killed with SIGKILL leaves a log that reads cleanly up to the last event it
// received (lost: at most an event being written at that instant). A power loss can still lose
// what the kernel has not written back yet; that is not flushed with fsync on purpose (it can
// stall for long enough to drop messages at 1 kHz).
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace lcm {
class LogFile;
}

namespace tp::log {

class Recorder {
 public:
  // Creates (truncates) the log. Throws std::runtime_error when it cannot be opened.
  explicit Recorder(const std::string& log_path);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Appends one event with receive time `utime` [us since Unix epoch]. Returns false when the
  // write or the flush failed (disk full, I/O error): the file is then cut back to the last
  // complete event and nothing more is written (every later call returns false).
  bool Write(const std::string& channel, const void* data, int size, int64_t utime);

  int64_t events() const { return events_; }
  int64_t bytes() const { return bytes_; }       // payload bytes written
  int64_t write_errors() const { return write_errors_; }
  const std::map<std::string, int64_t>& per_channel() const { return per_channel_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> file_;
  int64_t events_ = 0, bytes_ = 0, write_errors_ = 0;
  long good_bytes_ = 0;  // file size after the last complete event
  bool full_ = false;
  std::map<std::string, int64_t> per_channel_;
};

}  // namespace tp::log
