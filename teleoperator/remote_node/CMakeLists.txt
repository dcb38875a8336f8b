# tp-remote-sim's safety around any RemoteRobot (teleoperator/remote_model/remote_robot.hpp),
# written once; it knows no backend (the table and the process' main: teleoperator/remote_app).
add_library(tp_remote_node remote_node.cpp)
add_library(tp::remote_node ALIAS tp_remote_node)
target_include_directories(tp_remote_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_node PUBLIC tp::remote_model tp::runtime)

tp_add_gtest(remote_node_test
  SOURCES test/remote_node_test.cpp
  LIBS tp::remote_node tp::remote_app
  TIMEOUT 300)
