add_library(tp_wheel_sim platform_sim.cpp)
add_library(tp::wheel_sim ALIAS tp_wheel_sim)
target_include_directories(tp_wheel_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_wheel_sim PUBLIC tp::model_config tp::can tp::platform_math tp::runtime)

tp_add_gtest(wheel_sim_test SOURCES test/platform_sim_test.cpp LIBS tp::wheel_sim)
