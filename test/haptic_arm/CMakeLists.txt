# Multi-process test of tp-haptic-arm against the simulated device (LCM ports 7720-7729).
add_executable(tp-test-arm-sim arm_sim_helper.cpp)
target_link_libraries(tp-test-arm-sim PRIVATE tp::arm_sim tp::haptic_arm)
set_target_properties(tp-test-arm-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test)

tp_add_gtest(haptic_arm_process_test SOURCES haptic_arm_process_test.cpp LIBS tp::haptic_arm tp::estop_station
  TIMEOUT 60)
add_dependencies(haptic_arm_process_test tp-test-arm-sim tp-haptic-arm tp-estop)
