add_library(tp_haptic_arm
  haptic_arm_config.cpp admittance.cpp walls.cpp controller.cpp device.cpp ideal_device.cpp
  node.cpp)
add_library(tp::haptic_arm ALIAS tp_haptic_arm)
target_include_directories(tp_haptic_arm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_haptic_arm PUBLIC tp::model_config tp::kinematics tp::runtime tp::geometry tp::tdpa)

add_executable(tp-haptic-arm main.cpp)
target_link_libraries(tp-haptic-arm PRIVATE tp::haptic_arm)

tp_add_gtest(haptic_arm_test
  SOURCES test/admittance_test.cpp test/controller_test.cpp test/node_test.cpp
  LIBS tp::haptic_arm tp::arm_sim)

# The control cycle must not allocate: this test replaces malloc and friends to count calls.
tp_add_gtest(haptic_arm_no_malloc_test
  SOURCES test/no_malloc_test.cpp
  LIBS tp::haptic_arm tp::arm_sim)
