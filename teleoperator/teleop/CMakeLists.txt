# tp-teleop-arm and tp-teleop-base: the teleoperator-side controllers (LCM in, LCM out).
add_library(tp_teleop teleop.cpp grasp.cpp)
add_library(tp::teleop ALIAS tp_teleop)
target_include_directories(tp_teleop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_teleop PUBLIC tp::remote_model tp::runtime tp::geometry tp::tdpa)

add_executable(tp-teleop-arm arm_main.cpp)
target_link_libraries(tp-teleop-arm PRIVATE tp::teleop)
add_executable(tp-teleop-base base_main.cpp)
target_link_libraries(tp-teleop-base PRIVATE tp::teleop)

tp_add_gtest(teleop_test SOURCES test/teleop_test.cpp LIBS tp::teleop)
# The grasp force controller on the Bullet simulation (both arm nodes and tp-remote-sim's node).
tp_add_gtest(grasp_test SOURCES test/grasp_test.cpp LIBS tp::teleop tp::remote_node tp::remote_sim TIMEOUT 300)
