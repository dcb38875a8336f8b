#pragma once
// CanBus: send and receive classic CAN frames, the seam where the wheel modules plug in. Above it,
// the wheel protocol (wheel_protocol.hpp) is the modules' contract, the same for the simulated
// modules (master/wheel_sim) and real ones. Two implementations: SocketCAN (raw socket on a named
// Linux interface such as can0 or vcan0) and frames carried over LCM (tp::can_frame_t) for
// simulation and tests; `can.backend` picks one (CanBackends). Both are non-blocking and never
// allocate in Send/Receive.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/can/can_frame.hpp"
#include "common/runtime/bus.hpp"
#include "common/runtime/messages.hpp"

namespace tp {

struct CanBusCounters {
  int64_t sent = 0;
  int64_t send_failed = 0;    // transport refused the frame (buffer full, interface down, ...)
  int64_t received = 0;
  int64_t rx_rejected = 0;    // malformed frames dropped by the transport layer
  int64_t rx_lost = 0;        // frames lost (queue overflow, LCM seq gaps)
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Queues one frame for transmission; false (and counted) when the transport refused it.
  virtual bool Send(const CanFrame& f) = 0;
  // Moves up to `max` received frames into out[0..n) without blocking; returns n.
  virtual int Receive(CanFrame* out, int max) = 0;
  virtual CanBusCounters counters() const = 0;
  // "socketcan:can0", "lcm:CAN_PLATFORM_TX>CAN_PLATFORM_RX", ...
  virtual std::string name() const = 0;
  // Empty while the transport works; else one line naming the bus and what is wrong with it
  // (e.g. the interface is down), set by the latest Send or Receive that failed for that reason
  // and cleared by the next that succeeds. No allocation: the texts are made at construction.
  virtual const std::string& fault() const { return kNoFault; }

 protected:
  static inline const std::string kNoFault;
};

// Frames over LCM: Send publishes on `tx_channel`, Receive drains `rx_channel`. The controller
// uses (CAN_PLATFORM_TX, CAN_PLATFORM_RX), the simulated wheel modules the reverse.
class LcmCanBus final : public CanBus {
 public:
  // queue_capacity bounds the frames kept between two Receive calls (oldest dropped, counted).
  LcmCanBus(Bus& bus, const std::string& tx_channel, const std::string& rx_channel,
            int queue_capacity = 256);
  bool Send(const CanFrame& f) override;
  int Receive(CanFrame* out, int max) override;
  CanBusCounters counters() const override;
  std::string name() const override { return name_; }

 private:
  Publisher<can_frame_t> pub_;
  QueueSubscriber<can_frame_t> sub_;
  std::vector<Sample<can_frame_t>> scratch_;  // reserved to queue_capacity: Drain never reallocates
  size_t next_ = 0;                           // next unread entry of scratch_
  can_frame_t msg_{};
  std::string name_;
  int64_t sent_ = 0, send_failed_ = 0, received_ = 0;
};

// Raw SocketCAN on `interface`. Throws std::runtime_error at construction with one line naming
// the interface and the fix when the kernel has no CAN support or the interface does not exist
// or is down. Frames the kernel dropped because the socket's receive queue was full are counted
// in rx_lost (SO_RXQ_OVFL). A send refused because the interface went down (or vanished, or its
// transmit queue is full) raises fault() until a send succeeds again.
class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(const std::string& interface);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  bool Send(const CanFrame& f) override;
  int Receive(CanFrame* out, int max) override;
  CanBusCounters counters() const override { return counters_; }
  std::string name() const override { return "socketcan:" + interface_; }
  const std::string& fault() const override { return *fault_; }

 private:
  void OnError(int err);
  std::string interface_;
  int fd_ = -1;
  CanBusCounters counters_;
  uint32_t drops_seen_ = 0;  // the kernel's SO_RXQ_OVFL count at the last received frame
  std::string fault_down_, fault_gone_, fault_queue_full_, fault_other_;
  const std::string* fault_ = &kNoFault;
};

// The names `can.backend` may take ("lcm", "socketcan"): the table in can_bus.cpp, where a new
// CanBus implementation takes one line. The configs check against this list.
std::vector<std::string> CanBackends();
// Opens the configured backend: "lcm" (on `bus`, controller-side channels) or "socketcan"
// (on `interface`). Throws like the constructors above, and std::runtime_error naming
// can.backend, the value and the choices for an unknown one.
std::unique_ptr<CanBus> MakeControllerCanBus(const std::string& backend,
                                             const std::string& interface, Bus& bus);
// The same for the wheel modules' end of the bus (the simulated modules): "lcm" sends on
// CAN_PLATFORM_RX and receives CAN_PLATFORM_TX; "socketcan" is the same interface as the
// controller's.
std::unique_ptr<CanBus> MakeModuleCanBus(const std::string& backend, const std::string& interface,
                                         Bus& bus);

}  // namespace tp
