# tp_dtrack: ART DTrack ASCII datagram parser/writer (pure, fuzzable; the sockets are
# common/runtime/udp.hpp).
add_library(tp_dtrack dtrack.cpp)
add_library(tp::dtrack ALIAS tp_dtrack)
target_include_directories(tp_dtrack PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tp_dtrack PUBLIC Eigen3::Eigen)

tp_add_gtest(dtrack_test SOURCES test/dtrack_test.cpp
  LIBS tp::dtrack)
