add_library(tp_platform platform_config.cpp platform_node.cpp)
add_library(tp::platform ALIAS tp_platform)
target_include_directories(tp_platform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_platform PUBLIC tp::model_config tp::platform_math tp::can tp::runtime)

add_executable(tp-platform main.cpp)
target_link_libraries(tp-platform PRIVATE tp::platform)

tp_add_gtest(platform_node_test
  SOURCES test/platform_config_test.cpp test/platform_node_test.cpp
  LIBS tp::platform tp::wheel_sim)
