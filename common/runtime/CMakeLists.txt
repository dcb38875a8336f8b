add_library(tp_runtime
  bus.cpp lcm_bus.cpp udpm_bus.cpp channel_filter.cpp lanes.cpp channels.cpp lcm_datagram.cpp memory_bus.cpp
  clock.cpp loop.cpp estop.cpp lifecycle.cpp node.cpp cli.cpp udp.cpp messages.cpp log_parts.cpp)
add_library(tp::runtime ALIAS tp_runtime)
target_include_directories(tp_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_runtime PUBLIC tp::config tp::lcmtypes lcm yaml-cpp CLI11::CLI11 spdlog::spdlog fmt::fmt
  Eigen3::Eigen Threads::Threads)
target_compile_definitions(tp_runtime PRIVATE TP_VERSION="${PROJECT_VERSION}")

tp_add_gtest(runtime_test
  SOURCES test/bus_test.cpp test/udpm_bus_test.cpp test/loop_test.cpp test/node_test.cpp test/estop_test.cpp test/lifecycle_test.cpp test/udp_test.cpp
  LIBS tp::runtime)
