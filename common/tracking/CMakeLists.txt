# tp_dtrack: ART DTrack ASCII datagram parser/writer (pure, fuzzable) and small UDP sockets.
add_library(tp_dtrack dtrack.cpp udp.cpp)
add_library(tp::dtrack ALIAS tp_dtrack)
target_include_directories(tp_dtrack PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_dtrack PUBLIC Eigen3::Eigen)

# tp_pose_config: `{xyz, rpy_deg}` poses in configuration files (tp-tracking, tp-master-sim).
add_library(tp_pose_config pose_config.cpp)
add_library(tp::pose_config ALIAS tp_pose_config)
target_include_directories(tp_pose_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_pose_config PUBLIC Eigen3::Eigen tp::runtime)

tp_add_gtest(dtrack_test SOURCES test/dtrack_test.cpp test/udp_test.cpp test/pose_config_test.cpp
  LIBS tp::dtrack tp::pose_config)
