#pragma once
// Writes an LCM event log one event at a time, each flushed to the kernel before the next is
// taken, so a recorder killed with SIGKILL leaves a log that reads cleanly up to the last event it
// received (lost: at most an event being written at that instant). A power loss can still lose
// what the kernel has not written back yet; that is not flushed with fsync on purpose (it can
// stall for long enough to drop messages at 1 kHz). With a split size the log is written in parts
// (log.lcm, log.001.lcm, ...: LogPartPath in log_io.hpp), each a complete LCM log of at most that
// many bytes (an event larger than the size gets a part of its own).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lcm {
class LogFile;
}

namespace tp::log {

class Recorder {
 public:
  // Creates (truncates) the log's first part. split_bytes: the size of a part (0: one file).
  // Throws std::runtime_error when it cannot be opened.
  explicit Recorder(const std::string& log_path, int64_t split_bytes = 0);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Appends one event with receive time `utime` [us since Unix epoch]. Returns false when the
  // write or the flush failed, or the next part could not be created (disk full, I/O error): the
  // part is then cut back to the last complete event (a new part left empty is removed) and
  // nothing more is written (every later call returns false).
  bool Write(const std::string& channel, const void* data, int size, int64_t utime);

  int64_t events() const { return events_; }
  int64_t bytes() const { return bytes_; }       // payload bytes written
  int64_t write_errors() const { return write_errors_; }
  const std::map<std::string, int64_t>& per_channel() const { return per_channel_; }
  const std::string& path() const { return path_; }   // the part being written
  const std::vector<std::string>& parts() const { return parts_; }  // every part so far

 private:
  bool OpenNextPart();
  std::string first_path_, path_;
  int64_t split_bytes_ = 0;
  std::vector<std::string> parts_;
  std::unique_ptr<lcm::LogFile> file_;
  int64_t events_ = 0, bytes_ = 0, write_errors_ = 0;
  long good_bytes_ = 0;  // file size after the last complete event
  bool full_ = false;
  std::map<std::string, int64_t> per_channel_;
};

}  // namespace tp::log
