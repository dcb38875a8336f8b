#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/can/can_bus.hpp"
#include "common/can/wheel_protocol.hpp"
#include "common/runtime/node.hpp"

namespace tp {
namespace {

using ::testing::HasSubstr;

TEST(LcmCanBus, CarriesFramesBothWaysBetweenControllerAndModules) {
  MemoryBus controller_side;
  MemoryBus module_side(controller_side.medium());
  LcmCanBus controller(controller_side, channels::kCanTx, channels::kCanRx);
  LcmCanBus modules(module_side, channels::kCanRx, channels::kCanTx);

  wheelcan::Setpoint sp;
  sp.angle = 0.5;
  sp.speed = -0.25;
  sp.enable = true;
  const CanFrame tx = wheelcan::EncodeSetpoint(3, sp);
  ASSERT_TRUE(controller.Send(tx));
  ASSERT_TRUE(controller.Send(wheelcan::EncodeSync(9)));
  module_side.HandleAll();
  controller_side.HandleAll();

  CanFrame rx[8];
  ASSERT_EQ(modules.Receive(rx, 8), 2);
  EXPECT_EQ(rx[0], tx);
  EXPECT_EQ(rx[1], wheelcan::EncodeSync(9));
  EXPECT_EQ(controller.Receive(rx, 8), 0);  // the controller does not hear its own TX channel

  ASSERT_TRUE(modules.Send(wheelcan::EncodeHeartbeat(0, wheelcan::kStateOperational)));
  controller_side.HandleAll();
  ASSERT_EQ(controller.Receive(rx, 8), 1);
  EXPECT_EQ(rx[0].id, 0x701u);
  EXPECT_EQ(controller.counters().sent, 2);
  EXPECT_EQ(controller.counters().received, 1);
}

TEST(LcmCanBus, ReceiveHandsOutAtMostMaxFramesAndKeepsTheRest) {
  MemoryBus a;
  MemoryBus b(a.medium());
  LcmCanBus tx(a, "T", "R");
  LcmCanBus rx(b, "R", "T");
  for (int i = 0; i < 5; ++i) tx.Send(wheelcan::EncodeSync(static_cast<uint8_t>(i)));
  b.HandleAll();
  CanFrame out[2];
  std::vector<int> counters;
  for (int k = 0; k < 4; ++k) {
    const int n = rx.Receive(out, 2);
    for (int i = 0; i < n; ++i) counters.push_back(out[i].data[0]);
  }
  EXPECT_EQ(counters, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(LcmCanBus, RejectsAndCountsMalformedCarrierMessages) {
  MemoryBus a;
  MemoryBus b(a.medium());
  LcmCanBus rx(b, "R", "T");
  Publisher<can_frame_t> raw(a, "T");
  can_frame_t m{};
  m.id = 0x181;
  m.dlc = 12;
  raw.Publish(m);
  m.dlc = 2;
  m.data[6] = 1;
  raw.Publish(m);
  m.data[6] = 0;
  raw.Publish(m);  // fine
  b.HandleAll();
  CanFrame out[4];
  EXPECT_EQ(rx.Receive(out, 4), 1);
  EXPECT_EQ(rx.counters().rx_rejected, 2);
}

TEST(LcmCanBus, RefusesToSendMalformedFrames) {
  MemoryBus a;
  LcmCanBus bus(a, "T", "R");
  CanFrame f;
  f.id = 0x900;
  EXPECT_FALSE(bus.Send(f));
  EXPECT_EQ(bus.counters().send_failed, 1);
}

// This machine's kernel has no CAN support; on one that has, the interface does not exist.
// Either way the constructor must fail with one line naming the interface and the fix.
TEST(SocketCanBus, FailsAtStartWithAClearMessageNamingTheInterfaceAndTheFix) {
  try {
    SocketCanBus bus("vcantp7");
    FAIL() << "opened a SocketCAN interface that should not exist";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("'vcantp7'"));
    EXPECT_THAT(what, HasSubstr("modprobe"));
    EXPECT_THAT(what, HasSubstr("ip link add dev vcantp7 type vcan"));
    EXPECT_THAT(what, HasSubstr("can.backend: lcm"));
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

TEST(SocketCanBus, RejectsAnInvalidInterfaceName) {
  EXPECT_THROW(SocketCanBus(""), std::runtime_error);
  EXPECT_THROW(SocketCanBus("an_interface_name_too_long"), std::runtime_error);
}

TEST(MakeControllerCanBus, PicksTheBackendByName) {
  MemoryBus a;
  EXPECT_EQ(MakeControllerCanBus("lcm", "", a)->name(), "lcm:CAN_PLATFORM_TX>CAN_PLATFORM_RX");
  EXPECT_THROW(MakeControllerCanBus("socketcan", "vcantp7", a), std::runtime_error);
  EXPECT_EQ(MakeModuleCanBus("lcm", "", a)->name(), "lcm:CAN_PLATFORM_RX>CAN_PLATFORM_TX");
  try {
    MakeControllerCanBus("usb", "", a);
    ADD_FAILURE() << "unknown backend accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("can.backend: value 'usb' is not one of: lcm, socketcan"));
  }
  EXPECT_EQ(CanBackends(), (std::vector<std::string>{"lcm", "socketcan"}));
}

}  // namespace
}  // namespace tp
