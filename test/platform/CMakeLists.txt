# Platform integration: tp-platform's library or process against the simulated wheel modules.
add_library(tp_platform_test_support STATIC fake_arms.cpp)
target_include_directories(tp_platform_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_platform_test_support PUBLIC tp::platform_math tp::lcmtypes)

tp_add_gtest(platform_closed_loop_test
  SOURCES platform_closed_loop_test.cpp
  LIBS tp::platform tp::wheel_sim tp_platform_test_support)

# The paper's circle through the platform's control chain and the simulated wheel modules.
tp_add_gtest(steering_circle_test
  SOURCES steering_circle_test.cpp
  LIBS tp::platform tp::wheel_sim tp::master_sim)
