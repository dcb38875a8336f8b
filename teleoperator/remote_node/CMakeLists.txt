# tp-remote-sim: the remote robot's process. The safety around any RemoteRobot
# (teleoperator/remote_model/remote_robot.hpp) is written once here; the robot is the one
# config/remote_sim.yaml's `backend` names (teleoperator/remote_sim: Bullet, or the kinematic robot).
add_library(tp_remote_node remote_node.cpp)
add_library(tp::remote_node ALIAS tp_remote_node)
target_include_directories(tp_remote_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_node PUBLIC tp::remote_sim tp::remote_model tp::runtime)

add_executable(tp-remote-sim main.cpp)
target_link_libraries(tp-remote-sim PRIVATE tp::remote_node)

tp_add_gtest(remote_node_test
  SOURCES test/remote_node_test.cpp
  LIBS tp::remote_node
  TIMEOUT 300)
