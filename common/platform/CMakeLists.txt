add_library(tp_platform_math
  optimisation.cpp controller.cpp wheel_kinematics.cpp odometry.cpp
  platform_cycle.cpp)
add_library(tp::platform_math ALIAS tp_platform_math)
target_include_directories(tp_platform_math PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_platform_math PUBLIC tp::geometry tp::lcmtypes Eigen3::Eigen)

tp_add_gtest(platform_math_test
  SOURCES test/optimisation_test.cpp test/controller_test.cpp test/wheel_kinematics_test.cpp
          test/odometry_test.cpp test/platform_cycle_test.cpp
  LIBS tp::platform_math)
