// SocketCAN backend: a raw CAN_RAW socket bound to one interface, non-blocking.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "common/can/can_bus.hpp"

namespace tp {
namespace {

std::string FixHint(const std::string& interface) {
  const bool virt = interface.rfind("vcan", 0) == 0;
  std::string hint = "fix: load CAN support with 'sudo modprobe can_raw";
  hint += virt ? " vcan'" : "' (and the driver of your adapter)";
  if (virt) {
    hint += ", create the interface with 'sudo ip link add dev " + interface +
            " type vcan' and bring it up with 'sudo ip link set up " + interface + "'";
  } else {
    hint += ", then 'sudo ip link set " + interface + " up type can bitrate 1000000'";
  }
  hint += "; or run the simulation backend with can.backend: lcm";
  return hint;
}

}  // namespace

SocketCanBus::SocketCanBus(const std::string& interface) : interface_(interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw std::runtime_error("SocketCAN: invalid interface name '" + interface +
                             "' (1.." + std::to_string(IFNAMSIZ - 1) + " characters)");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error("SocketCAN: cannot open a raw CAN socket for interface '" +
                             interface + "': " + std::strerror(err) +
                             (err == EAFNOSUPPORT || err == EPROTONOSUPPORT
                                  ? " (this kernel has no CAN support loaded); "
                                  : "; ") +
                             FixHint(interface));
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("SocketCAN: interface '" + interface + "' not found (" +
                             std::strerror(err) + "); " + FixHint(interface));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("SocketCAN: cannot bind to interface '" + interface + "': " +
                             std::strerror(err) + "; " + FixHint(interface));
  }
  if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && !(ifr.ifr_flags & IFF_UP)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("SocketCAN: interface '" + interface +
                             "' is down; fix: 'sudo ip link set up " + interface + "'");
  }
  // The kernel counts the frames it drops for a full receive queue; Receive reads the count.
  const int on = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on));
  const std::string bus = "CAN socketcan:" + interface + ": ";
  fault_down_ = bus + "interface is down (" + std::strerror(ENETDOWN) + "); fix: 'sudo ip link set " +
                interface + " up'";
  fault_gone_ = bus + "interface is gone (" + std::strerror(ENODEV) + "); fix: reconnect the adapter and restart";
  fault_queue_full_ = bus + "transmit queue full (" + std::strerror(ENOBUFS) +
                      "): no module acknowledges (bus unpowered, unterminated, wrong bit rate?) or the "
                      "queue is too short ('sudo ip link set " + interface + " txqueuelen 100')";
  fault_other_ = bus + "send failed";
}

void SocketCanBus::OnError(int err) {
  switch (err) {
    case EAGAIN:  // the socket's own send buffer, for a moment: a lost frame, counted, no fault
      break;
    case ENETDOWN: fault_ = &fault_down_; break;
    case ENODEV:
    case ENXIO: fault_ = &fault_gone_; break;
    case ENOBUFS: fault_ = &fault_queue_full_; break;
    default: fault_ = &fault_other_; break;
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanBus::Send(const CanFrame& f) {
  if (CheckCanFrame(f) != nullptr) {
    ++counters_.send_failed;
    return false;
  }
  can_frame raw{};
  raw.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.rtr ? CAN_RTR_FLAG : 0u);
  raw.can_dlc = f.dlc;
  std::memcpy(raw.data, f.data, 8);
  const ssize_t n = ::send(fd_, &raw, sizeof(raw), MSG_DONTWAIT);
  if (n != static_cast<ssize_t>(sizeof(raw))) {
    ++counters_.send_failed;
    OnError(n < 0 ? errno : EIO);
    return false;
  }
  ++counters_.sent;
  fault_ = &kNoFault;
  return true;
}

int SocketCanBus::Receive(CanFrame* out, int max) {
  int n = 0;
  while (n < max) {
    can_frame raw{};
    iovec iov{&raw, sizeof(raw)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t r = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (r < 0) {
      // EAGAIN: nothing more queued. The interface going down is reported once (the socket's
      // pending error), as ENETDOWN; sends then fail with it as long as it is down.
      if (errno == ENETDOWN || errno == ENODEV) OnError(errno);
      break;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        counters_.rx_lost += static_cast<uint32_t>(drops - drops_seen_);  // wraps like the kernel's
        drops_seen_ = drops;
      }
    }
    if (r != static_cast<ssize_t>(sizeof(raw)) || (raw.can_id & CAN_ERR_FLAG)) {
      ++counters_.rx_rejected;
      continue;
    }
    CanFrame f;
    f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
    f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.dlc = raw.can_dlc;
    if (f.dlc > 8) {
      ++counters_.rx_rejected;
      continue;
    }
    std::memcpy(f.data, raw.data, f.dlc);
    out[n++] = f;
    ++counters_.received;
  }
  return n;
}

}  // namespace tp
