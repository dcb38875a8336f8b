#pragma once
// The local control line of an e-stop station: an abstract UNIX stream socket (scoped to the
// network namespace, so one per site), taking one command line per connection from processes of
// the same user or root (SO_PEERCRED), never from the network.
#include <functional>
#include <string>

namespace tp::estop {

// The socket name of station `station` on the LCM bus `lcm_url` (its address and port, so that
// stations of two buses on one host do not meet).
std::string ControlSocketName(const std::string& station, const std::string& lcm_url);

class ControlServer {
 public:
  // Listens on `name`. Throws std::runtime_error (naming the station) when the name is taken,
  // i.e. the station already runs.
  explicit ControlServer(const std::string& name);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  // Serves the connections waiting (at most `max` of them), each with one line: the reply of
  // handler(line) goes back. Waits up to timeout_ms for the first. Returns how many were served.
  int Serve(int timeout_ms, const std::function<std::string(const std::string&)>& handler, int max = 8);
  int refused() const { return refused_; }  // connections of other users

 private:
  int fd_ = -1;
  int refused_ = 0;
};

// Sends `line` to the station at `name` and returns its reply. Throws std::runtime_error when no
// station listens there or it does not answer within timeout_ms.
std::string SendControl(const std::string& name, const std::string& line, int timeout_ms = 2000);

}  // namespace tp::estop
