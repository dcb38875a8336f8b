# The remote robot model shared by tp-remote-sim and its controllers (no Bullet, no LCM).
add_library(tp_remote_model arm_kinematics.cpp robot_model.cpp kinematic_robot.cpp)
add_library(tp::remote_model ALIAS tp_remote_model)
target_include_directories(tp_remote_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_model PUBLIC tp::runtime Eigen3::Eigen)

tp_add_gtest(remote_model_test
  SOURCES test/arm_kinematics_test.cpp test/motion_limits_test.cpp test/robot_model_test.cpp
  LIBS tp::remote_model)
