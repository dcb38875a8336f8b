add_library(tp_estop_station station.cpp control_socket.cpp)
add_library(tp::estop_station ALIAS tp_estop_station)
target_link_libraries(tp_estop_station PUBLIC tp::runtime)
target_include_directories(tp_estop_station PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(tp-estop main.cpp)
target_link_libraries(tp-estop PRIVATE tp_estop_station)

tp_add_gtest(estop_test SOURCES test/station_test.cpp LIBS tp::estop_station)
