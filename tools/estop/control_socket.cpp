#include "tools/estop/control_socket.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace tp::estop {
namespace {

constexpr size_t kMaxLine = 512;

sockaddr_un Address(const std::string& name, socklen_t* len) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  // Abstract namespace: a leading NUL, no file, gone with the process.
  const size_t n = std::min(name.size(), sizeof(a.sun_path) - 1);
  std::memcpy(a.sun_path + 1, name.data(), n);
  *len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + n);
  return a;
}

// Reads one line (without its newline) within timeout_ms; "" on timeout or error.
std::string ReadLine(int fd, int timeout_ms) {
  std::string line;
  char c;
  while (line.size() < kMaxLine) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    const ssize_t n = read(fd, &c, 1);
    if (n <= 0 || c == '\n') break;
    line.push_back(c);
  }
  return line;
}

bool WriteAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = send(fd, s.data() + done, s.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

std::string ControlSocketName(const std::string& station, const std::string& lcm_url) {
  // The bus is its address and port (udpm://239.255.76.67:7667?ttl=0 -> 239.255.76.67:7667): the
  // options (ttl, lanes) do not make another bus.
  const size_t begin = lcm_url.find("://");
  const size_t from = begin == std::string::npos ? 0 : begin + 3;
  const std::string bus = lcm_url.substr(from, lcm_url.find('?', from) - from);
  return "tp-estop/" + station.substr(0, 64) + "@" + bus.substr(0, 40);
}

ControlServer::ControlServer(const std::string& name) {
  fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("e-stop control socket: ") + std::strerror(errno));
  socklen_t len;
  const sockaddr_un a = Address(name, &len);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&a), len) != 0 || listen(fd_, 8) != 0) {
    const int e = errno;
    close(fd_);
    throw std::runtime_error("e-stop control socket @" + name + ": " + std::strerror(e) +
                             (e == EADDRINUSE ? " (this station already runs on this host and bus)" : ""));
  }
}

ControlServer::~ControlServer() {
  if (fd_ >= 0) close(fd_);
}

int ControlServer::Serve(int timeout_ms, const std::function<std::string(const std::string&)>& handler,
                         int max) {
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) return 0;
  int served = 0;
  while (served < max) {
    const int c = accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) break;
    ucred cred{};
    socklen_t cl = sizeof(cred);
    if (getsockopt(c, SOL_SOCKET, SO_PEERCRED, &cred, &cl) != 0 || (cred.uid != 0 && cred.uid != getuid())) {
      ++refused_;
      WriteAll(c, "refused: only the station's user or root may command it\n");
    } else {
      const std::string line = ReadLine(c, 200);
      WriteAll(c, handler(line) + "\n");
    }
    close(c);
    ++served;
  }
  return served;
}

std::string SendControl(const std::string& name, const std::string& line, int timeout_ms) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  socklen_t len;
  const sockaddr_un a = Address(name, &len);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&a), len) != 0) {
    const int e = errno;
    close(fd);
    throw std::runtime_error("no e-stop station listens at @" + name + " (" + std::strerror(e) +
                             "): start it with `tp-estop station --name NAME` on this host and bus");
  }
  std::string reply;
  if (WriteAll(fd, line + "\n")) reply = ReadLine(fd, timeout_ms);
  close(fd);
  if (reply.empty()) throw std::runtime_error("the e-stop station at @" + name + " did not answer");
  return reply;
}

}  // namespace tp::estop
