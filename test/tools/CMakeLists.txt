# Multi-process tests of tp-spy and tp-log (ports 7760-7769), with their own test publisher.
add_executable(tp-test-publisher test_publisher.cpp)
target_link_libraries(tp-test-publisher PRIVATE tp::runtime)
set_target_properties(tp-test-publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test)

get_target_property(_tp_lcm_jar lcm-java JAR_FILE)
tp_add_gtest(tools_test SOURCES tools_test.cpp LIBS tp::log tp::lcmreflect tp::lcmtypes yaml-cpp
  TIMEOUT 180)
target_compile_definitions(tools_test PRIVATE TP_LCM_JAR="${_tp_lcm_jar}"
  TP_TOOLS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(tools_test tp-test-publisher tp-spy tp-log tp_lcmtypes_python)
if(TARGET tp_lcmtypes_jar)
  add_dependencies(tools_test tp_lcmtypes_jar)
endif()
# Upstream lcm-logger and lcm-logplayer on the demo's URL beside the whole loopback stack (port 7773).
tp_add_gtest(upstream_stack_test SOURCES upstream_stack_test.cpp LIBS tp::runtime tp::log tp::lcmtypes
  TIMEOUT 300 LABELS e2e SERIAL)
target_compile_definitions(upstream_stack_test PRIVATE TP_LCM_BIN="${lcm_DIR}/../../../bin")
add_dependencies(upstream_stack_test tp-launch tp-master-sim tp-haptic-arm tp-platform tp-tracking tp-remote-sim
  tp-teleop-arm tp-teleop-base tp-estop)
