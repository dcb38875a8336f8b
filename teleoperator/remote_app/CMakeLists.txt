# tp-remote-sim's composition root: the table of remote backends (kRemoteBackends: the Bullet
# simulation, the kinematic robot; a driver adds one line), the loading of config/remote_sim.yaml
# into the node's settings, the world and the selected robot, and the process' main.
add_library(tp_remote_app backends.cpp)
add_library(tp::remote_app ALIAS tp_remote_app)
target_include_directories(tp_remote_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_remote_app PUBLIC tp::remote_node tp::remote_sim tp::remote_model tp::runtime)

add_executable(tp-remote-sim main.cpp)
target_link_libraries(tp-remote-sim PRIVATE tp::remote_app)

tp_add_gtest(remote_app_test
  SOURCES test/backends_test.cpp
  LIBS tp::remote_app)
