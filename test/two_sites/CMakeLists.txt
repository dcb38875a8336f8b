# Two hosts on one machine (netns.sh) and the tests across them: multicast on one LAN, tp-bridge
# across networks, a closed loop over a delayed bridge. The programs land in build/test/.
add_library(tp_two_sites_loop stand_in_loop.cpp)
target_include_directories(tp_two_sites_loop PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(two_sites_probe probe.cpp)
target_link_libraries(two_sites_probe PRIVATE tp::bridge)
add_executable(two_sites_attacker attacker.cpp)
target_link_libraries(two_sites_attacker PRIVATE tp::bridge)
add_executable(two_sites_loop_master loop_master.cpp)
target_link_libraries(two_sites_loop_master PRIVATE tp::runtime tp_two_sites_loop)
add_executable(two_sites_loop_remote loop_remote.cpp)
target_link_libraries(two_sites_loop_remote PRIVATE tp::runtime tp_two_sites_loop)
set_target_properties(two_sites_probe two_sites_attacker two_sites_loop_master two_sites_loop_remote
  PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test)

tp_add_gtest(two_sites_model_test SOURCES model_test.cpp LIBS tp_two_sites_loop)

# Needs root and network namespaces; skips (with the reason) where they are missing.
tp_add_gtest(two_sites_test SOURCES two_sites_test.cpp LIBS tp::runtime TIMEOUT 120 LABELS netns)
add_dependencies(two_sites_test tp-bridge tp-keys two_sites_probe two_sites_attacker two_sites_loop_master two_sites_loop_remote
  tp-estop tp-remote-sim tp-tracking)

# The real master and teleoperator stacks in the two namespaces (one LAN, bridged, bridged with
# 150 ms each way and passivity, 50 ms each way without), recorded and evaluated like the demo.
# Needs root and network namespaces. The sweep of delays and losses: label sweep (tools/tp sweep),
# excluded from tools/tp test.
set(_tp_stack_programs tp-bridge tp-keys two_sites_probe tp-launch tp-log tp-report tp-master-sim
  tp-haptic-arm tp-platform tp-tracking tp-remote-sim tp-teleop-arm tp-teleop-base tp-estop)
tp_add_gtest(two_sites_stacks_test SOURCES stacks_test.cpp LIBS tp::runtime yaml-cpp TIMEOUT 600
  LABELS netns SERIAL)
add_dependencies(two_sites_stacks_test ${_tp_stack_programs})
tp_add_gtest(two_sites_sweep_test SOURCES sweep_test.cpp LIBS tp::runtime yaml-cpp TIMEOUT 600
  LABELS sweep SERIAL)
add_dependencies(two_sites_sweep_test ${_tp_stack_programs})
