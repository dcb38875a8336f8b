add_library(tp_can can_bus.cpp can_frame.cpp wheel_protocol.cpp lcm_can_bus.cpp socketcan_bus.cpp)
add_library(tp::can ALIAS tp_can)
target_include_directories(tp_can PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_can PUBLIC tp::runtime tp::lcmtypes)

tp_add_gtest(can_test
  SOURCES test/can_frame_test.cpp test/wheel_protocol_test.cpp test/can_bus_test.cpp
  LIBS tp::can)
