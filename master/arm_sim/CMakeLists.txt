# ViSHaRD7 mechanics for tp-master-sim (no process of its own).
add_library(tp_arm_sim arm_sim.cpp)
add_library(tp::arm_sim ALIAS tp_arm_sim)
target_include_directories(tp_arm_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_arm_sim PUBLIC tp::kinematics tp::runtime)

tp_add_gtest(arm_sim_test
  SOURCES test/arm_sim_test.cpp
  LIBS tp::arm_sim)
