add_library(tp_bridge
  datagram.cpp bridge_config.cpp seq_tracker.cpp link_emulator.cpp bridge.cpp udp_link.cpp
  bridge_node.cpp site_keys.cpp secure_link.cpp clock_offset.cpp)
add_library(tp::bridge ALIAS tp_bridge)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(tp_bridge PUBLIC tp::runtime PkgConfig::SODIUM)
add_executable(tp-bridge main.cpp)
target_link_libraries(tp-bridge PRIVATE tp::bridge)
add_executable(tp-keys keys_main.cpp)
target_link_libraries(tp-keys PRIVATE tp::bridge)

tp_add_gtest(bridge_test
  SOURCES test/datagram_test.cpp test/bridge_config_test.cpp test/seq_tracker_test.cpp
          test/link_emulator_test.cpp test/bridge_test.cpp test/bridge_node_test.cpp
          test/lcm_decode_test.cpp test/secure_link_test.cpp test/site_keys_test.cpp
          test/clock_offset_test.cpp
  LIBS tp::bridge)
